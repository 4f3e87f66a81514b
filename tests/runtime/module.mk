# SPDX-License-Identifier: Apache-2.0
# Kiosk runtime: the sd_notify protocol and the health gate (src/core/sdnotify.h, watchdog.h), the
# appliance under a fake service manager (sdn_listen), exit statuses for a supervisor, the systemd
# unit and the board files.
TESTS += test_watchdog
test_watchdog_SRCS := tests/runtime/test_watchdog.c
test_watchdog_DEPS := core
$(B)/tests/runtime/sdn_listen: $(B)/obj/tests/runtime/sdn_listen.o
	@mkdir -p $(@D)
	$(CC) $(LDFLAGS) -o $@ $^ $(LDLIBS)
EXTRA_TEST += $(B)/tests/runtime/sdn_listen $(B)/libusb-replay.so $(DEFAULT_CAPTURE)
SCRIPT_TESTS += tests/runtime/test_run_notify.sh tests/runtime/test_run_exit.sh tests/runtime/test_run_hotplug.sh tests/runtime/test_run_unpaced.sh
SCRIPT_TESTS += tests/runtime/test_systemd_unit.sh tests/runtime/test_board_files.sh
SCRIPT_TESTS += tests/runtime/test_loss_tracking.sh tests/runtime/test_run_outputs_health.sh
