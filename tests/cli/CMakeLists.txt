tseg_test(test_cli test_cli.c LABELS slow TIMEOUT 900)
add_dependencies(test_cli transeg)
tseg_test(test_cli_inputs test_cli_inputs.c LABELS fast)
add_dependencies(test_cli_inputs transeg)
