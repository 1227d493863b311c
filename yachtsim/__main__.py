from yachtsim.cli.main import main

raise SystemExit(main())
