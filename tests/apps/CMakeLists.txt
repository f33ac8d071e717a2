# End-to-end: the closed loop on the pen task in simulation (each test a whole run: tens of seconds).
rekep_add_test(test_closed_loop SOURCES test_closed_loop.cpp DEPS rekep_trial LABELS integration)
