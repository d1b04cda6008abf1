"""The `mcbf` command line itself: every command has --help, and an unknown scenario is a clear error
naming the shipped ones. (Its runs are tested in closed_loop/test_experiments.py, its refusals of bad
input in test_validation_table.py.)"""

import pytest

from mcbf import cli


@pytest.mark.parametrize("command", [[], ["run"], ["compare"], ["plot"], ["main"]])
def test_every_command_has_help(command, capsys):
    with pytest.raises(SystemExit) as e:
        cli.main([*command, "--help"])
    assert e.value.code == 0
    assert "usage: mcbf" in capsys.readouterr().out


def test_unknown_scenario_is_a_clear_error(capsys):
    assert cli.main(["run", "no-such-scenario", "--no-animation", "--quiet"]) == 2
    err = capsys.readouterr().err
    assert "no-such-scenario" in err and "turn90" in err  # names the shipped ones
