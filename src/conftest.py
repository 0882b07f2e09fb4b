"""Shared by the packages' pytest suites (src/*/test): `figures`, tables of measured figures that a test fills
(title -> lines) and the run's summary prints, so that the log shows them even when every test passes and its own
output is captured."""

import pytest

FIGURES = pytest.StashKey[dict[str, list[str]]]()


@pytest.fixture(scope="session")
def figures(pytestconfig) -> dict[str, list[str]]:
    return pytestconfig.stash.setdefault(FIGURES, {})


def pytest_terminal_summary(terminalreporter, config) -> None:
    for title, lines in config.stash.get(FIGURES, {}).items():
        terminalreporter.section(title)
        for line in lines:
            terminalreporter.write_line(line)
