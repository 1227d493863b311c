"""`yachtsim live`: the real-time training simulator (docs/live.md).

session (the loop), helm + commands (what any input does), inputs (keyboard, UDP control
port), instruments (NMEA 0183 / AIS out), peer (a second boat: another process or a recorded
log), start (start-line tactics, boat-on-boat relation), livelog (MCAP, rerun, Foxglove),
resume (a session from any instant of a recording), clock (wall or simulated time).
"""
