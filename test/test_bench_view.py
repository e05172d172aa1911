"""The view's benchmark opens the page where fikm_view serves it, once it answers.

Under load fikm_view can start serving well after fikm_node is ready, and viser moves to the
next port when the one asked for is taken: the browser must not go to a port by guess
(``.ci/loaded``, 2026-12-25: the quick benchmark's browser found no server there).
"""
from http.server import BaseHTTPRequestHandler, HTTPServer
import threading
import time

import pytest

from fikm_ros.bench.view import served_url
from fikm_ros.errors import FikmError


class _Ok(BaseHTTPRequestHandler):
    def do_GET(self):  # noqa: N802 - http.server's name
        self.send_response(200)
        self.end_headers()
        self.wfile.write(b'ok')

    def log_message(self, *args):
        pass


class _Process:
    def __init__(self, code):
        self.code = code

    def poll(self):
        return self.code


class _Procs:
    """What served_url reads of Processes: fikm_view's log so far, and who is alive."""

    def __init__(self, log, exit_code=None):
        self.text = log
        self.procs = {'fikm_view': _Process(exit_code)}

    def log(self, name):
        assert name == 'fikm_view'
        return self.text

    def alive(self):
        code = self.procs['fikm_view'].code
        return 'fikm_view running' if code is None else f'fikm_view exited {code}'


@pytest.fixture
def server():
    httpd = HTTPServer(('127.0.0.1', 0), _Ok)
    thread = threading.Thread(target=httpd.serve_forever, daemon=True)
    thread.start()
    yield httpd.server_address[1]
    httpd.shutdown()
    httpd.server_close()


def test_the_page_is_where_the_log_says(server):
    url = f'http://127.0.0.1:{server}/'
    procs = _Procs(f'[INFO] [fikm_view]: serving the view at {url}\n')
    assert served_url(procs, timeout=5.0) == url


def test_a_view_that_never_serves_is_an_error_naming_its_log():
    procs = _Procs('[INFO] [fikm_view]: loading meshes\n')
    with pytest.raises(FikmError, match='(?s)served nothing.*loading meshes'):
        served_url(procs, timeout=0.5)


def test_a_view_that_exits_is_an_error_at_once():
    procs = _Procs('[ERROR] [fikm_view]: parameter port = 0 must be in 1..65535\n', 1)
    started = time.monotonic()
    with pytest.raises(FikmError, match='(?s)fikm_view exited 1.*port = 0'):
        served_url(procs, timeout=60.0)
    assert time.monotonic() - started < 30.0  # not the whole wait


def test_a_url_that_never_answers_is_an_error_naming_it():
    with HTTPServer(('127.0.0.1', 0), _Ok) as closed:  # a port nothing listens on after
        port = closed.server_address[1]
    procs = _Procs(f'serving the view at http://127.0.0.1:{port}/\n')
    with pytest.raises(FikmError, match=f'127.0.0.1:{port}/ did not answer'):
        served_url(procs, timeout=1.0)
