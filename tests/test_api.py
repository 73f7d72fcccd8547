"""The examples of docs/api.md, run as they are written, each in an empty folder."""
from __future__ import annotations

import re

import pytest

from conftest import REPO

EXAMPLES = re.findall(r"```python\n(.*?)```", (REPO / "docs" / "api.md").read_text(), re.S)


def test_the_page_has_examples():
    assert len(EXAMPLES) >= 4


@pytest.mark.parametrize("code", EXAMPLES, ids=[f"example{i}" for i in range(len(EXAMPLES))])
def test_api_example_runs(code, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    exec(compile(code, "docs/api.md", "exec"), {})


def test_unknown_render_option_is_refused(tmp_path):
    from monkey_render import api
    from monkey_render.errors import ConfigError

    with api.Session() as session, pytest.raises(ConfigError, match="render option 'qualty'"):
        session.render(api.load_scene("solar_system"), tmp_path / "o", frames=1, qualty=3)
