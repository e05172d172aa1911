"""Broken robot files and bad parameters: one clear line naming the problem, no traceback."""
import subprocess

from conftest import DATA
from live_helpers import DOMAIN_ID
import pytest
import yaml

from fikm_ros.cli.main import main
from fikm_ros.live.processes import executable, private_env
from fikm_ros.paths import config_dir, load_yaml

NO_LIMITS = ('<robot name="x"><link name="base_link"/><link name="tool0"/>'
             '<joint name="j" type="revolute"><parent link="base_link"/><child link="tool0"/>'
             '<axis xyz="0 0 1"/></joint></robot>')


@pytest.fixture
def files(tmp_path):
    """Broken robot files, by kind."""
    paths = {'missing': tmp_path / 'missing.urdf', 'malformed': tmp_path / 'malformed.urdf',
             'no_limits': tmp_path / 'no_limits.urdf', 'dh_column': tmp_path / 'dh.yaml'}
    paths['malformed'].write_text('<robot name="x"><link name="base_link"/>')
    paths['no_limits'].write_text(NO_LIMITS)
    paths['dh_column'].write_text('joints:\n  - {a: 1.0, alfa: 0.0}\n')
    paths['not_yaml'] = tmp_path / 'not_yaml.yaml'
    paths['not_yaml'].write_text('joints:\n  - {a: 1.0, alpha: [0.0\n')
    return paths


CASES = [('missing', 'cannot read'), ('malformed', 'malformed XML'),
         ('no_limits', 'no <limit'), ('dh_column', 'alfa'), ('not_yaml', 'not valid YAML')]


def test_yaml_is_read_as_safe_load_reads_it():
    """libyaml's parser (fikm_ros.paths.load_yaml) gives every shipped YAML file's document."""
    files = sorted(config_dir().rglob('*.yaml'))
    assert len(files) > 10
    for path in files:
        assert load_yaml(path.read_text()) == yaml.safe_load(path.read_text()), path


@pytest.mark.parametrize('kind, words', CASES)
def test_cli_robot_file_errors(files, kind, words, capsys):
    """fikm solve on a broken robot file: exit 2, one line naming the file and the problem."""
    assert main(['solve', '--robot', str(files[kind]), '--target', '0.1', '0', '0']) == 2
    err = capsys.readouterr().err
    assert err.count('\n') == 1 and words in err and files[kind].name in err


def test_cli_tip_not_below_base(capsys):
    """A chain whose tip is not below its base is named."""
    assert main(['solve', '--urdf', str(DATA / 'ur_style_arm.urdf'), '--base', 'tool0',
                 '--tip', 'base_link', '--target', '0.1', '0', '0']) == 2
    assert 'not below' in capsys.readouterr().err


def node_fails(*params):
    """Start fikm_node with params; return (exit code, stderr+stdout)."""
    args = [executable('fikm_node'), '--ros-args']
    for p in params:
        args += ['-p', p]
    proc = subprocess.run(args, env=private_env(DOMAIN_ID), capture_output=True, text=True,
                          timeout=60)
    return proc.returncode, proc.stderr + proc.stdout


@pytest.mark.parametrize('params, words', [
    (['rate_hz:=0.0'], 'rate_hz = 0.0 must be > 0'),
    (['mode:=fast'], "mode 'fast': use one of indirect"),
    (['target_timeout_s:=-1.0'], 'target_timeout_s = -1.0 must be > 0'),
    (['rate_hz:=fast'], 'parameter rate_hz'),
    (['robot:=nope'], "no robot 'nope'"),
    (['preset:=papr'], "preset 'papr': use one of paper"),
    (['iterations:=0'], 'parameter iterations = 0 must be in [1, 1000]'),
])
def test_node_bad_parameter_stops_with_one_line(params, words):
    """A bad parameter stops fikm_node with exit code 1 and one line naming it."""
    code, out = node_fails(*params)
    assert code == 1 and words in out and 'Traceback' not in out, out
    assert len([line for line in out.splitlines() if 'error' in line]) == 1, out


@pytest.mark.parametrize('kind, words', CASES)
def test_node_broken_robot_file(files, kind, words):
    """fikm_node given a broken robot file exits 1 with one line naming the file."""
    code, out = node_fails(f'robot:={files[kind]}')
    assert code == 1 and words in out and files[kind].name in out and 'Traceback' not in out


def test_node_broken_robot_description():
    """A robot_description without joint limits is named."""
    code, out = node_fails(f'robot_description:={NO_LIMITS}')
    assert code == 1 and 'robot_description' in out and 'no <limit' in out


@pytest.mark.parametrize('exe', ['fikm_node', 'sim_arm_node', 'target_player'])
@pytest.mark.parametrize('bad, words', [(['-p', 'robot:='], "'-p robot:='"),
                                        (['-p'], 'trailing -p flag')])
def test_unparsable_ros_arguments_are_one_line(exe, bad, words):
    """ROS arguments rcl cannot parse: one line naming them, exit 1, no traceback."""
    proc = subprocess.run([executable(exe), '--ros-args', *bad], env=private_env(DOMAIN_ID),
                          capture_output=True, text=True, timeout=60)
    out = proc.stderr + proc.stdout
    assert proc.returncode == 1 and 'Traceback' not in out, out
    lines = [line for line in out.splitlines() if line.strip()]
    assert len(lines) == 1 and 'bad ROS arguments' in lines[0] and words in lines[0], out


BROKEN_YAML = 'objects:\n  - {type: box, size: [0.1, 0.2\n'


def test_cli_scenario_file_not_yaml(tmp_path, capsys):
    """fikm sim on a scenario file that is not YAML: exit 2, one line naming it and where."""
    path = tmp_path / 'broken.yaml'
    path.write_text(BROKEN_YAML)
    assert main(['sim', '--scenario', str(path)]) == 2
    err = capsys.readouterr().err
    assert err.count('\n') == 1 and 'not valid YAML' in err and 'line 3' in err, err
    assert path.name in err


@pytest.mark.parametrize('reader', ['scene', 'rules'])
def test_scene_and_rule_files_not_yaml(tmp_path, reader):
    """A collision scene or rule base file that is not YAML: a ConfigError of one line."""
    from fikm_ros.collision.scene import load_scene_file
    from fikm_ros.errors import ConfigError
    from fikm_ros.fuzzy.rulebase import load_rulebases
    path = tmp_path / 'broken.yaml'
    path.write_text(BROKEN_YAML)
    with pytest.raises(ConfigError) as caught:
        (load_scene_file if reader == 'scene' else load_rulebases)(path)
    text = str(caught.value)
    assert '\n' not in text and 'not valid YAML' in text and 'line 3' in text, text
