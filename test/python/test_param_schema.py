"""config/default.yaml and docs/NODE.md against the parameter schema (src/ros/param_tables.cpp,
src/ros/input_registry.cpp), as `dkff_param_schema` prints it: every key's value in default.yaml is the schema's
default, the "[default X]" notes beside them agree, every per-input key is documented there, and NODE.md's
generated tables are what `make param-docs` writes."""
import json
import os
import re
import subprocess

import pytest
import yaml

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.realpath(__file__))))
DEFAULT_YAML = os.path.join(REPO, "config", "default.yaml")
NODE_MD = os.path.join(REPO, "docs", "NODE.md")


def schema_executable():
    try:
        from catkin.find_in_workspaces import find_in_workspaces
    except ImportError:
        return None
    found = find_in_workspaces(["libexec"], project="dkff_localization", path="dkff_param_schema",
                               first_match_only=True)
    return found[0] if found else None


EXE = schema_executable()
needs_exe = pytest.mark.skipif(EXE is None, reason="dkff_param_schema not built (source <ws>/devel/setup.bash)")


def schema(mode):
    out = subprocess.run([EXE, mode], capture_output=True, text=True, check=True, timeout=30).stdout
    return {key: json.loads(value) for key, value in (line.split("\t") for line in out.splitlines())}


def flatten(tree, prefix=""):
    flat = {}
    for key, value in tree.items():
        if isinstance(value, dict):
            flat.update(flatten(value, prefix + key + "."))
        else:
            flat[prefix + key] = value
    return flat


def same(a, b):
    if isinstance(a, bool) or isinstance(b, bool):
        return a is b
    if isinstance(a, (int, float)) and isinstance(b, (int, float)):
        return float(a) == float(b)
    return a == b


@needs_exe
def test_default_yaml_values_are_the_schema_defaults():
    with open(DEFAULT_YAML) as f:
        config = flatten({k: v for k, v in yaml.safe_load(f).items() if k != "inputs"})
    defaults = schema("--defaults")
    missing = sorted(set(defaults) - set(config))
    unknown = sorted(set(config) - set(defaults))
    wrong = ["%s: %r in default.yaml, %r in the schema" % (k, config[k], v)
             for k, v in sorted(defaults.items()) if k in config and not same(config[k], v)]
    assert not missing, "keys of the schema missing from default.yaml: %s" % missing
    assert not unknown, "keys of default.yaml that the schema does not know: %s" % unknown
    assert not wrong, "\n".join(wrong)


def bracket_defaults(text):
    """(key path, text of "[default X]") of each `key: value  # ... [default X]` of default.yaml."""
    notes, stack, current = [], [], None
    for line in text.splitlines():
        m = re.match(r"^( *)([a-z_0-9]+):(.*)$", line)
        if m and not line.lstrip().startswith("#"):
            indent = len(m.group(1))
            stack = [(i, k) for i, k in stack if i < indent]
            current = ".".join([k for _, k in stack] + [m.group(2)])
            stack.append((indent, m.group(2)))
        elif not line.lstrip().startswith("#"):
            current = None
        if current and "#" in line:
            note = re.search(r"\[default ([^\]]+)\]", line.split("#", 1)[1])
            if note:
                notes.append((current, note.group(1)))
    return notes


@needs_exe
def test_default_yaml_notes_agree_with_the_schema():
    with open(DEFAULT_YAML) as f:
        notes = bracket_defaults(f.read())
    defaults = schema("--defaults")
    assert len(notes) > 50, "the [default X] notes of default.yaml were not found"
    wrong = []
    for key, note in notes:
        if key not in defaults or note in ("as shown", "zeros"):
            continue
        value = yaml.safe_load(note)
        if isinstance(value, str):  # PyYAML reads 1e-10 as a string
            try:
                value = float(value)
            except ValueError:
                pass
        if not same(value, defaults[key]):
            wrong.append("%s: [default %s] in default.yaml, %r in the schema" % (key, note, defaults[key]))
    assert not wrong, "\n".join(wrong)


@needs_exe
def test_default_yaml_documents_every_input_key():
    with open(DEFAULT_YAML) as f:
        comments = "\n".join(line for line in f if line.lstrip().startswith("#"))
    keys = sorted({k.split(".", 1)[1] for k in schema("--input-defaults")})
    missing = [k for k in keys if not re.search(r"\b%s\b" % re.escape(k), comments)]
    assert not missing, "per-input keys not described in default.yaml's comments: %s" % missing


@needs_exe
def test_node_md_tables_are_generated_from_the_schema():
    p = subprocess.run([EXE, "--check", NODE_MD], capture_output=True, text=True, timeout=30)
    assert p.returncode == 0, p.stderr + "\n(run `make param-docs` after changing the schema)"


@needs_exe
def test_check_fails_on_a_stale_table(tmp_path):
    with open(NODE_MD) as f:
        doc = f.read()
    stale = tmp_path / "NODE.md"
    stale.write_text(doc.replace("| `frequency` | d | Hz | 30 |", "| `frequency` | d | Hz | 50 |"))
    assert "| `frequency` | d | Hz | 30 |" in doc
    p = subprocess.run([EXE, "--check", str(stale)], capture_output=True, text=True, timeout=30)
    assert p.returncode == 1 and "disagrees" in p.stderr
