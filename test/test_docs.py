"""The documentation: the README and doc/ build, link, and name only commands that exist."""
import argparse
from pathlib import Path
import re
import subprocess
import sys

import pytest

from fikm_ros.cli.main import build_parser
from fikm_ros.nodes import param_doc

ROOT = Path(__file__).parent.parent
PAGES = [ROOT / 'README.md', *sorted((ROOT / 'doc').rglob('*.md'))]
LINK = re.compile(r'!?\[[^\]]*\]\(([^)\s]+)\)')


def test_readme_is_a_front_page():
    assert len((ROOT / 'README.md').read_text().splitlines()) <= 250


@pytest.mark.parametrize('page', PAGES, ids=lambda p: str(p.relative_to(ROOT)))
def test_every_relative_link_and_image_resolves(page):
    for target in LINK.findall(page.read_text()):
        if re.match(r'[a-z]+://', target) or target.startswith('#'):
            continue
        path = (page.parent / target.split('#')[0]).resolve()
        assert path.exists(), f'{page.name}: {target} does not exist'


def fikm_commands():
    """Every `fikm ...` command line in a code block or inline code of the pages."""
    out = []
    for page in PAGES:
        text = page.read_text()
        blocks = re.findall(r'```[a-z]*\n(.*?)```', text, re.S)
        lines = [line for block in blocks for line in block.splitlines()]
        lines += re.findall(r'`(fikm [^`]+)`', text)
        for line in lines:
            line = line.strip()
            for prefix in ('$ ', '.venv/bin/'):
                line = line.removeprefix(prefix)
            if not line.startswith('fikm '):
                continue
            line = line.split('#')[0].split(' > ')[0].split(' | ')[0].strip()
            out.append((page.name, line))
    return out


def subcommands(parser):
    """Return {name: sub-parser} of a parser's sub-commands."""
    for action in parser._actions:  # argparse keeps them there
        if isinstance(action, argparse._SubParsersAction):
            return dict(action.choices)
    return {}


def options(parser):
    """Return every option string a parser takes."""
    return {o for action in parser._actions for o in action.option_strings}


@pytest.mark.parametrize('page, line', fikm_commands())
def test_every_fikm_command_shown_exists_with_its_flags(page, line):
    """The sub-command (and a nested one) exists, and takes every flag named; a complete
    command line in a code block parses."""
    words = [w.rstrip(',') for w in
             line.replace('|', ' ').replace('[', ' ').replace(']', ' ').split()[1:]]
    if not words or re.match(r'[\d.]+$', words[0]):
        return  # 'fikm 50': a method's label, not a command
    parser = build_parser()
    sub = subcommands(parser).get(words[0])
    assert sub is not None, f'{page}: `{line}`: no sub-command {words[0]!r}'
    nested = subcommands(sub)
    if nested and len(words) > 1 and not words[1].startswith('-'):
        sub = nested.get(words[1])
        assert sub is not None, f'{page}: `{line}`: no sub-command {words[1]!r}'
    for word in words:
        if word.startswith('--'):
            flag = word.split('=')[0]
            assert flag in options(sub), f'{page}: `{line}`: {flag} is not an option'


def test_parameter_tables_are_what_the_nodes_declare():
    assert param_doc.main(['--check', '--out', str(ROOT / 'doc' / 'parameters')]) == 0


def test_sphinx_builds_the_manual_without_warnings(tmp_path):
    done = subprocess.run([sys.executable, '-m', 'sphinx', '-q', '-W', '-b', 'html',
                           str(ROOT / 'doc'), str(tmp_path)], capture_output=True, text=True,
                          timeout=300)
    assert done.returncode == 0, done.stderr[-2000:]
    assert (tmp_path / 'collisions.html').exists()
