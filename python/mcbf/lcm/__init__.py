"""mcbf over LCM: the log reader (log), the live monitor (monitor), the lock-step demo (demo) and their
commands (cli). The message types generated from msgs/*.lcm are mcbf.lcmtypes."""
