# SPDX-License-Identifier: Apache-2.0
# Command-line messages on bad input: what a user sees names the file, the field and the limit.
SCRIPT_TESTS += tests/cli/test_cli_messages.sh
SCRIPT_TESTS += tests/cli/test_run_rate.sh
SCRIPT_TESTS += tests/cli/test_version.sh
SCRIPT_TESTS += tests/cli/test_convert_progress.sh
