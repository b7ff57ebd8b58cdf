"""Provider defaults from roboasm.toml and the user's config file: precedence and one-line errors."""

from __future__ import annotations

from pathlib import Path

import pytest

from roboasm.errors import ConfigError, InputError
from roboasm.llm.config import BUILTIN_SOURCE, LlmConfig, load_llm_config, resolve_spec, user_config_path
from roboasm.llm.spec import LlmSpec


def _write(path: Path, text: str) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(text, encoding="utf-8")
    return path


@pytest.fixture
def design(tmp_path: Path) -> Path:
    folder = tmp_path / "design"
    _write(folder / "roboasm.toml", '[llm]\nspec = "anthropic:claude-sonnet-4-5"\ntimeout = 30\n')
    return folder


@pytest.fixture
def user(tmp_path: Path) -> Path:
    return _write(
        tmp_path / "home" / "config.toml", '[llm]\nspec = "openai:gpt-4o"\nretries = 5\nstream = true\n'
    )


def test_the_command_line_wins(design: Path, user: Path) -> None:
    spec, config, source = resolve_spec("openai:gpt-5", design, user)
    assert (spec, source) == (LlmSpec("openai", "gpt-5"), "--llm")
    assert (config.timeout, config.retries, config.stream) == (30.0, 5, True), "file settings still apply"


def test_the_design_folder_wins_over_the_user_file(design: Path, user: Path) -> None:
    spec, config, source = resolve_spec(None, design, user)
    assert spec == LlmSpec("anthropic", "claude-sonnet-4-5") and source == str(design / "roboasm.toml")
    assert (config.timeout, config.retries, config.stream, config.max_tokens) == (30.0, 5, True, 8192)


def test_the_user_file_then_the_builtin_default(tmp_path: Path, user: Path) -> None:
    assert resolve_spec(None, tmp_path / "no-design", user)[::2] == (LlmSpec("openai", "gpt-4o"), str(user))
    spec, config, source = resolve_spec(None, None, tmp_path / "missing.toml")
    assert (spec, config, source) == (LlmSpec("builtin"), LlmConfig(), BUILTIN_SOURCE)


def test_a_design_file_without_a_spec_leaves_the_choice_to_the_user_file(tmp_path: Path, user: Path) -> None:
    folder = tmp_path / "d"
    _write(folder / "roboasm.toml", "[llm]\nmax_tokens = 1024\n\n[other]\nkept = 'for its own reader'\n")
    spec, config, source = resolve_spec(None, folder, user)
    assert (spec.kind, source, config.max_tokens, config.retries) == ("openai", str(user), 1024, 5)


def test_the_user_file_honours_xdg_config_home(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("XDG_CONFIG_HOME", str(tmp_path / "xdg"))
    path = _write(tmp_path / "xdg" / "roboasm" / "config.toml", '[llm]\nspec = "files:inbox"\n')
    assert user_config_path() == path
    assert resolve_spec(None, None)[::2] == (LlmSpec("files", "inbox"), str(path))
    monkeypatch.delenv("XDG_CONFIG_HOME")
    monkeypatch.setenv("HOME", str(tmp_path / "home"))
    assert user_config_path() == tmp_path / "home" / ".config" / "roboasm" / "config.toml"


def test_an_unknown_key_names_the_file_the_key_and_the_valid_keys(tmp_path: Path) -> None:
    path = _write(tmp_path / "roboasm.toml", "[llm]\ntimout = 5\n")
    with pytest.raises(ConfigError) as caught:
        load_llm_config(path)
    message = str(caught.value)
    assert message.startswith(f"{path}: unknown key 'timout' in [llm]") and "\n" not in message
    assert "valid: api_key_env, max_tokens, retries, spec, stream, timeout" in message


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        ("[llm\nspec = 1\n", "malformed TOML"),
        ("llm = 3\n", "[llm] must be a table"),
        ("[llm]\nretries = -1\n", "key llm.retries: Input should be greater than or equal to 0"),
        ('[llm]\nspec = "gemini:pro"\n', "key llm.spec: bad --llm value 'gemini:pro'"),
    ],
)
def test_bad_files_are_one_line_errors(tmp_path: Path, text: str, expected: str) -> None:
    folder = tmp_path / "design"
    path = _write(folder / "roboasm.toml", text)
    with pytest.raises(ConfigError) as caught:
        resolve_spec(None, folder, tmp_path / "missing.toml")
    message = str(caught.value)
    assert message.startswith(f"{path}: {expected}") and "\n" not in message
    assert isinstance(caught.value, InputError) and caught.value.exit_code == 2


def test_a_bad_command_line_value_is_an_input_error(tmp_path: Path) -> None:
    with pytest.raises(InputError, match=r"^--llm: bad --llm value"):
        resolve_spec("gemini", None, tmp_path / "missing.toml")
