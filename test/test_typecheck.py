"""mypy over the package, as ``make typecheck`` runs it: in the suite, so that make test's
two workers share its 20 s (cold cache) instead of waiting for it first."""
from pathlib import Path

from mypy import api

ROOT = Path(__file__).parent.parent


def test_the_package_type_checks():
    """mypy with the project's configuration (mypy.ini) reports no error."""
    out, err, code = api.run([str(ROOT / 'fikm_ros'), '--config-file', str(ROOT / 'mypy.ini'),
                              '--cache-dir', str(ROOT / '.mypy_cache')])
    assert code == 0, (out + err)[-3000:]
