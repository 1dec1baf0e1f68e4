"""The ``serialdyn`` command line: naming a command imports only that command, and help still
lists them all."""

import subprocess
import sys

import pytest

from serialdyn.cli import COMMANDS, main


def test_top_level_help_lists_every_command(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["--help"])
    assert exc.value.code == 0
    out = capsys.readouterr().out
    assert all(name in out for name in COMMANDS)


def test_unknown_command_lists_the_valid_ones(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["ttx"])
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert "invalid choice: 'ttx'" in err and all(repr(name) in err for name in COMMANDS)


def test_a_command_imports_its_own_module_alone():
    code = ("import sys; from serialdyn.cli import main\n"
            "try:\n    main(['ttr', '--help'])\nexcept SystemExit:\n    pass\n"
            "print(sorted(m for m in sys.modules if m.startswith('serialdyn.commands.')))")
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert res.stdout.strip().splitlines()[-1] == "['serialdyn.commands.ttr']"
