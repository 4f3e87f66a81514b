# SPDX-License-Identifier: Apache-2.0
# Command-line messages: bad input names the file, the field and the limit; the package step, the
# converters, run's total line and `version` say what they do (docs/developing.md).
SCRIPT_TESTS += tests/cli/test_cli_messages.sh
SCRIPT_TESTS += tests/cli/test_cmd_options.sh
SCRIPT_TESTS += tests/cli/test_run_rate.sh
SCRIPT_TESTS += tests/cli/test_version.sh
SCRIPT_TESTS += tests/cli/test_convert_progress.sh
SCRIPT_TESTS += tests/cli/test_deps_progress.sh
