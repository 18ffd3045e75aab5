"""tnav survey --cot against local listeners on loopback only: each target the shell stores is sent
as it happens, once and in the order stored, as the very document `export --format cot` writes of
the session at the end; over UDP multicast (joined on 127.0.0.1) and unicast, TCP across a listener
that closes and comes back, and TLS with a client certificate the server requires, across a
restart too. A server that
is down never holds up the shell: its events wait in the queue, `status` says so, and `quit`
warns of what was not sent."""

import json
import os
import socket
import subprocess
import tempfile
import time
import unittest

from test_cot_send import GROUP, StreamListener, make_certificates, server_context
from tnavcli import TNAV, run

OBSERVER = "45.0,126.0,100"


class SurveyShell:
    """A `tnav survey --no-window` fed a command at a time, each answered before the next."""

    def __init__(self, gpkg, *args):
        self.proc = subprocess.Popen([TNAV, "survey", gpkg, "--no-window", "--session", "s", *args],
                                     stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                                     text=True, bufsize=1)

    def command(self, line, expect):
        self.proc.stdin.write(line + "\n")
        self.proc.stdin.flush()
        while True:
            out = self.proc.stdout.readline()
            if not out:
                raise AssertionError(f"the shell ended before answering {line!r}: {self.proc.stderr.read()}")
            if expect in out:
                return out

    def quit(self):
        out, err = self.proc.communicate("quit\n", timeout=30)
        return self.proc.returncode, out, err


class SurveyCot(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.TemporaryDirectory()
        cls.certs = make_certificates(os.path.join(cls.tmp.name, "certs"))
        cls.count = 0

    @classmethod
    def tearDownClass(cls):
        cls.tmp.cleanup()

    def project(self):
        SurveyCot.count += 1
        gpkg = os.path.join(self.tmp.name, f"p{self.count}.gpkg")
        run("new", gpkg)
        return gpkg

    def exported(self, gpkg):
        """The session's documents as `export --format cot` writes them, by target name."""
        out = os.path.join(self.tmp.name, f"events{self.count}")
        run("export", gpkg, "--format", "cot", "-o", out)
        docs = {}
        for f in os.listdir(out):
            with open(os.path.join(out, f)) as fh:
                text = fh.read().rstrip("\n")
            docs[text.split('callsign="')[1].split('"')[0]] = text
        return docs

    def shoot(self, shell, names):
        for i, name in enumerate(names):
            shell.command(f"shoot {40 * i} 1 {300 + 50 * i} {name}", f"shot {name} stored")

    def survey(self, gpkg, url, names, *args):
        shell = SurveyShell(gpkg, "--cot", url, *args)
        shell.command(f"observer {OBSERVER} 0 1", "observer at")
        self.shoot(shell, names)
        return shell

    def datagrams(self, sock, n):
        sock.settimeout(10)
        return [sock.recv(65536).decode("utf-8") for _ in range(n)]

    def test_udp_unicast_each_target_once_in_order(self):
        gpkg = self.project()
        r = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        r.bind(("127.0.0.1", 0))
        url = f"udp://127.0.0.1:{r.getsockname()[1]}"
        shell = self.survey(gpkg, url, ["mast", "silo", "gate"])
        status = shell.command("status", "cot:")
        self.assertIn(url, status)
        code, out, err = shell.quit()
        self.assertEqual(code, 0, err)
        self.assertIn(f"cot: 3 events sent to {url}", out)
        docs = self.exported(gpkg)
        self.assertEqual(self.datagrams(r, 3), [docs["mast"], docs["silo"], docs["gate"]])
        # Nothing more: an unchanged target is not sent again.
        r.settimeout(0.5)
        with self.assertRaises(socket.timeout):
            r.recv(65536)
        r.close()

    def test_updated_target_sent_again_and_a_session_sent_at_start(self):
        gpkg = self.project()
        r = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        r.bind(("127.0.0.1", 0))
        url = f"udp://127.0.0.1:{r.getsockname()[1]}"
        shell = self.survey(gpkg, url, ["mast"])
        # A second shot of mast a few centimetres off: its adjusted position changes.
        shell.command("shoot 0 1 300.05 mast", "shot mast stored")
        code, _, err = shell.quit()
        self.assertEqual(code, 0, err)
        first, second = self.datagrams(r, 2)
        self.assertNotEqual(first, second)
        self.assertEqual(second, self.exported(gpkg)["mast"])
        # A shell opened on that session gives the team its targets at once.
        shell = SurveyShell(gpkg, "--cot", url)
        code, out, err = shell.quit()
        self.assertEqual(code, 0, err)
        self.assertEqual(self.datagrams(r, 1), [second])
        r.close()

    def test_udp_multicast(self):
        gpkg = self.project()
        r = socket.socket(socket.AF_INET, socket.SOCK_DGRAM, socket.IPPROTO_UDP)
        r.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        r.bind((GROUP, 0))
        r.setsockopt(socket.IPPROTO_IP, socket.IP_ADD_MEMBERSHIP, socket.inet_aton(GROUP) + socket.inet_aton("127.0.0.1"))
        url = f"udp://{GROUP}:{r.getsockname()[1]}"
        shell = self.survey(gpkg, url, ["mast", "silo"], "--cot-interface", "127.0.0.1")
        code, _, err = shell.quit()
        self.assertEqual(code, 0, err)
        docs = self.exported(gpkg)
        self.assertEqual(self.datagrams(r, 2), [docs["mast"], docs["silo"]])
        r.close()

    def test_tcp_across_a_listener_restart(self):
        gpkg = self.project()
        listener = StreamListener(close_after=2, down_for=1.5)
        url = f"tcp://127.0.0.1:{listener.port}"
        shell = self.survey(gpkg, url, ["mast", "silo"])
        deadline = time.time() + 10
        while listener.connections < 1 or len(listener.events) < 2:
            self.assertLess(time.time(), deadline, "the first two events did not arrive")
            time.sleep(0.05)
        # The listener is down now: the shell answers at once, and the shots wait in the queue.
        started = time.time()
        shell.command("shoot 120 1 500 gate", "shot gate stored")
        shell.command("shoot 200 1 700 bridge", "shot bridge stored")
        self.assertLess(time.time() - started, 1.0)
        code, out, err = shell.quit()
        self.assertEqual(code, 0, err)
        self.assertIn("cot: 4 events sent", out)
        docs = self.exported(gpkg)
        deadline = time.time() + 10
        while len(listener.events) < 4 and time.time() < deadline:
            time.sleep(0.05)
        # Every one, once, in the order stored.
        self.assertEqual(listener.events, [docs["mast"], docs["silo"], docs["gate"], docs["bridge"]])
        self.assertEqual(listener.connections, 2)
        listener.stop()

    def test_tls_with_a_client_certificate_across_a_listener_restart(self):
        gpkg = self.project()
        listener = StreamListener(context=server_context(self.certs), close_after=1, down_for=1.0)
        c = self.certs
        shell = self.survey(gpkg, f"tls://127.0.0.1:{listener.port}", ["mast"], "--cot-cert",
                            f"{c}/client.p12", "--cot-password", "atakatak", "--cot-ca", f"{c}/truststore.p12")
        deadline = time.time() + 10
        while len(listener.events) < 1:
            self.assertLess(time.time(), deadline, "the first event did not arrive")
            time.sleep(0.05)
        shell.command("shoot 40 1 350 silo", "shot silo stored")
        code, out, err = shell.quit()
        self.assertEqual(code, 0, err)
        self.assertIn("cot: 2 events sent", out)
        docs = self.exported(gpkg)
        deadline = time.time() + 10
        while len(listener.events) < 2 and time.time() < deadline:
            time.sleep(0.05)
        listener.stop()
        self.assertEqual(listener.events, [docs["mast"], docs["silo"]])
        # A new TLS session with the client certificate on each connection.
        self.assertEqual(listener.peer_names, ["tnav-client", "tnav-client"])

    def test_a_server_down_never_holds_up_the_shell(self):
        gpkg = self.project()
        s = socket.socket()
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
        s.close()
        started = time.time()
        shell = self.survey(gpkg, f"tcp://127.0.0.1:{port}", ["mast", "silo", "gate"])
        self.assertLess(time.time() - started, 5.0)
        status = shell.command("status", "cot:")
        self.assertRegex(status, r"0 sent, [1-3] waiting")
        code, out, err = shell.quit()
        self.assertEqual(code, 0, err)  # the shots are stored; only the feed failed
        self.assertIn(f"cot: 3 events not sent to tcp://127.0.0.1:{port}", err)
        self.assertIn("connect", err)
        self.assertEqual(len(json.loads(run("targets", gpkg, "--json").stdout)), 3)

    def test_bad_options(self):
        gpkg = self.project()
        proc = run("survey", gpkg, "--no-window", "--cot", "http://127.0.0.1:80", check=False)
        self.assertEqual(proc.returncode, 2)
        self.assertIn("'http'", proc.stderr)
        proc = run("survey", gpkg, "--no-window", "--cot-cert", "x.pem", check=False)
        self.assertEqual(proc.returncode, 2)
        self.assertIn("go with --cot URL", proc.stderr)
        proc = run("survey", gpkg, "--no-window", "--cot", "tls://127.0.0.1:1", "--cot-cert",
                   os.path.join(self.tmp.name, "missing.pem"), check=False)
        self.assertNotEqual(proc.returncode, 0)
        self.assertIn("missing.pem", proc.stderr)


if __name__ == "__main__":
    unittest.main()
