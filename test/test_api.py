"""The public API: what fikm_ros exports, and the README's example, run as written."""
import contextlib
import io
from pathlib import Path
import re
import subprocess
import sys

import fikm_ros

README = Path(__file__).parent.parent / 'doc' / 'running.md'


def test_exports_resolve():
    """Every name in __all__ imports, and importing the package imports no rclpy."""
    for name in fikm_ros.__all__:
        assert getattr(fikm_ros, name) is not None, name
    done = subprocess.run([sys.executable, '-c', 'import sys, fikm_ros; '
                           'fikm_ros.Controller; fikm_ros.read_messages; '
                           'print("rclpy" in sys.modules)'],
                          capture_output=True, text=True, check=True, timeout=60)
    assert done.stdout.strip() == 'False'


def test_readme_example_runs():
    """The README's 'use the core from Python' example converges to its target."""
    text = README.read_text()
    section = text[text.index('## Use the core from Python'):]
    code = re.search(r'```python\n(.*?)```', section, re.S).group(1)
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        exec(compile(code, 'README example', 'exec'), {})  # noqa: S102 - our own README
    assert out.getvalue().startswith('CONVERGED'), out.getvalue()
    assert len(code.strip().splitlines()) <= 12
