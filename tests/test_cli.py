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


def test_library_warnings_reach_the_user_explained(monkeypatch, capsys):
    import warnings

    from serialdyn import cli

    def noisy(args):
        warnings.warn('Creating legend with loc="best" can be slow with large amounts of data.', UserWarning,
                      stacklevel=1)
        warnings.warn("something else", RuntimeWarning, stacklevel=1)
        return 0

    monkeypatch.setattr(cli, "build_parser", lambda commands: _parser_running(noisy))
    with warnings.catch_warnings():
        warnings.simplefilter("default")
        assert cli.main(["ttr"]) == 0
    err = capsys.readouterr().err.splitlines()
    assert len(err) == 2 and all(line.startswith("serialdyn ttr: note: ") for line in err)
    assert "the figure is complete" in err[0] and "the results are computed all the same" in err[1]


def _parser_running(func):
    import argparse

    parser = argparse.ArgumentParser()
    parser.add_argument("command")
    parser.add_argument("--quiet", action="store_true")
    parser.set_defaults(func=func)
    return parser
