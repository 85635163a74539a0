"""Every command's --help shows the defaults there are, and no "(default: None)" where there is none."""
import importlib

import pytest

COMMANDS = ("agents.compare", "agents.junctions", "agents.demo", "agents.evaluate", "agents.throughput",
            "agents.experiments", "agents.shield", "agents.bottlenecks", "agents.choose", "agents.imitate")


@pytest.mark.parametrize("module", COMMANDS)
def test_help_names_real_defaults_only(module, capsys):
    with pytest.raises(SystemExit) as stop:
        importlib.import_module(module).main(["--help"])
    text = capsys.readouterr().out
    assert stop.value.code == 0 and "usage: python -m " + module in text
    assert "(default: None)" not in text and "(default: False)" not in text
    assert "(default: " in text   # the defaults that exist are still shown
