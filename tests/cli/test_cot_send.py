"""tnav cot-send against local listeners on loopback only: UDP multicast (joined on 127.0.0.1) and
unicast, one event per datagram; TCP, a stream split at `</event>` as TAK servers split it, across a
listener that closes after two events and comes back; TLS with a client certificate (PEM and
PKCS#12) that the server requires, with certificates the test makes with openssl. Every target is
delivered once, in the targets' order, as the very document `export --format cot` writes."""

import json
import os
import socket
import ssl
import subprocess
import tempfile
import threading
import time
import unittest

from tnavcli import TNAV, run

GROUP = "239.2.3.1"


def split_events(data):
    text = data.decode("utf-8")
    parts = text.split("</event>")
    assert parts[-1].strip() == "", parts[-1]
    return [p + "</event>" for p in parts[:-1]]


def make_certificates(d):
    """Two CAs, a server certificate for 127.0.0.1 and a client one ("tnav-client") signed by the
    first, and the client's PKCS#12 and a CA truststore as TAK servers issue them, in directory d."""
    os.makedirs(d)

    def ssl_cmd(*args):
        subprocess.run(["openssl", *args], check=True, capture_output=True, cwd=d)

    def sign(name, cn, ext, ca="ca"):
        ssl_cmd("req", "-newkey", "rsa:2048", "-nodes", "-keyout", f"{name}.key", "-out", f"{name}.csr", "-subj", f"/CN={cn}")
        with open(os.path.join(d, f"{name}.ext"), "w") as f:
            f.write(ext)
        ssl_cmd("x509", "-req", "-in", f"{name}.csr", "-CA", f"{ca}.pem", "-CAkey", f"{ca}.key", "-CAcreateserial",
                "-out", f"{name}.pem", "-days", "2", "-extfile", f"{name}.ext")

    for ca in ("ca", "other-ca"):
        ssl_cmd("req", "-x509", "-newkey", "rsa:2048", "-nodes", "-keyout", f"{ca}.key", "-out", f"{ca}.pem",
                "-days", "2", "-subj", f"/CN=tnav test {ca}")
    sign("server", "127.0.0.1", "subjectAltName=IP:127.0.0.1\nextendedKeyUsage=serverAuth\n")
    sign("client", "tnav-client", "extendedKeyUsage=clientAuth\n")
    ssl_cmd("pkcs12", "-export", "-in", "client.pem", "-inkey", "client.key", "-out", "client.p12",
            "-passout", "pass:atakatak")
    ssl_cmd("pkcs12", "-export", "-nokeys", "-in", "ca.pem", "-out", "truststore.p12", "-passout", "pass:atakatak")
    return d


def server_context(certs):
    """A TLS server that requires a client certificate signed by the test CA."""
    ctx = ssl.SSLContext(ssl.PROTOCOL_TLS_SERVER)
    ctx.load_cert_chain(os.path.join(certs, "server.pem"), os.path.join(certs, "server.key"))
    ctx.verify_mode = ssl.CERT_REQUIRED
    ctx.load_verify_locations(os.path.join(certs, "ca.pem"))
    return ctx


class StreamListener:
    """A TCP (or TLS) listener on 127.0.0.1 that takes connections one after another; after
    `close_after` events on its first connection it closes that connection and stops listening for
    `down_for` seconds."""

    def __init__(self, context=None, close_after=None, down_for=0.0):
        self.context, self.close_after, self.down_for = context, close_after, down_for
        self.sock = self.listen(0)
        self.port = self.sock.getsockname()[1]
        self.events, self.connections, self.peer_names = [], 0, []
        self.thread = threading.Thread(target=self.serve, daemon=True)
        self.thread.start()

    def listen(self, port):
        s = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
        s.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        s.bind(("127.0.0.1", port))
        s.listen(4)
        s.settimeout(30)
        return s

    def serve(self):
        while True:
            try:
                conn, _ = self.sock.accept()
            except (OSError, socket.timeout):
                return
            try:
                if self.context is not None:
                    conn = self.context.wrap_socket(conn, server_side=True)
                    cert = conn.getpeercert()
                    self.peer_names.append(dict(x[0] for x in cert["subject"])["commonName"] if cert else None)
            except (ssl.SSLError, OSError):
                conn.close()
                continue
            self.connections += 1
            first = self.connections == 1
            data = b""
            while True:
                chunk = conn.recv(65536)
                if not chunk:
                    break
                data += chunk
                if first and self.close_after and data.count(b"</event>") >= self.close_after:
                    break
            conn.close()
            # What arrived, as received (an event cut or sent twice fails split_events or the test).
            self.events += split_events(data)
            if first and self.close_after:
                # A restart: the listening socket goes too, and comes back on the same port later.
                self.sock.close()
                time.sleep(self.down_for)
                self.sock = self.listen(self.port)

    def stop(self):
        self.sock.close()


class CotSend(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.TemporaryDirectory()
        run("demo", "--out", os.path.join(cls.tmp.name, "demo"), "--no-pictures")
        cls.gpkg = os.path.join(cls.tmp.name, "demo", "demo.gpkg")
        out = os.path.join(cls.tmp.name, "events")
        run("export", cls.gpkg, "--format", "cot", "-o", out)
        by_name = {}
        for f in os.listdir(out):
            with open(os.path.join(out, f)) as fh:
                text = fh.read()
            name = text.split('callsign="')[1].split('"')[0]
            by_name[name] = text.rstrip("\n")
        names = [t["name"] for t in json.loads(run("targets", cls.gpkg, "--json").stdout)]
        # The documents in the targets' order, as cot-send is to send them.
        cls.expected = [by_name[n] for n in names]
        cls.certs = make_certificates(os.path.join(cls.tmp.name, "certs"))

    @classmethod
    def tearDownClass(cls):
        cls.tmp.cleanup()

    def server_context(self):
        return server_context(self.certs)

    def cot_send(self, url, *args, check=True):
        return run("cot-send", self.gpkg, url, *args, check=check)

    def datagrams(self, sock, n):
        sock.settimeout(10)
        return [sock.recv(65536).decode("utf-8") for _ in range(n)]

    def test_udp_multicast(self):
        r = socket.socket(socket.AF_INET, socket.SOCK_DGRAM, socket.IPPROTO_UDP)
        r.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        r.bind((GROUP, 0))
        r.setsockopt(socket.IPPROTO_IP, socket.IP_ADD_MEMBERSHIP, socket.inet_aton(GROUP) + socket.inet_aton("127.0.0.1"))
        port = r.getsockname()[1]
        proc = self.cot_send(f"udp://{GROUP}:{port}", "--interface", "127.0.0.1")
        self.assertIn(f"sent {len(self.expected)} events to udp://{GROUP}:{port}", proc.stdout)
        self.assertEqual(self.datagrams(r, len(self.expected)), self.expected)
        r.close()

    def test_udp_unicast_and_the_default(self):
        r = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        r.bind(("127.0.0.1", 0))
        self.cot_send(f"udp://127.0.0.1:{r.getsockname()[1]}")
        self.assertEqual(self.datagrams(r, len(self.expected)), self.expected)
        r.close()
        self.assertIn("udp://239.2.3.1:6969", run("cot-send", "--help").stdout)

    def test_tcp_stream(self):
        listener = StreamListener()
        proc = self.cot_send(f"tcp://127.0.0.1:{listener.port}")
        listener.thread.join(timeout=0)
        deadline = time.time() + 10
        while len(listener.events) < len(self.expected) and time.time() < deadline:
            time.sleep(0.05)
        self.assertEqual(listener.events, self.expected)
        self.assertNotIn("connections", proc.stdout)
        listener.stop()

    def test_tcp_across_a_listener_restart(self):
        listener = StreamListener(close_after=2, down_for=0.8)
        proc = self.cot_send(f"tcp://127.0.0.1:{listener.port}", "--interval", "0.3")
        deadline = time.time() + 10
        while len(listener.events) < len(self.expected) and time.time() < deadline:
            time.sleep(0.05)
        self.assertEqual(listener.events, self.expected)  # every one, once, in order
        self.assertEqual(listener.connections, 2)
        self.assertIn("(2 connections)", proc.stdout)
        listener.stop()

    def test_nothing_listening(self):
        s = socket.socket()
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
        s.close()
        proc = self.cot_send(f"tcp://127.0.0.1:{port}", "--retry-for", "0.5", check=False)
        self.assertEqual(proc.returncode, 1)
        self.assertIn(f"tcp://127.0.0.1:{port}", proc.stderr)
        self.assertIn("connect", proc.stderr)
        proc = self.cot_send("http://127.0.0.1:80", check=False)
        self.assertEqual(proc.returncode, 2)
        self.assertIn("'http'", proc.stderr)

    def tls(self, *args):
        listener = StreamListener(context=self.server_context())
        proc = self.cot_send(f"tls://127.0.0.1:{listener.port}", *args, "--retry-for", "2", check=False)
        deadline = time.time() + 10
        while proc.returncode == 0 and len(listener.events) < len(self.expected) and time.time() < deadline:
            time.sleep(0.05)
        listener.stop()
        return proc, listener

    def test_tls_pem_and_pkcs12(self):
        c = self.certs
        for args in (["--cert", f"{c}/client.pem", "--key", f"{c}/client.key", "--ca", f"{c}/ca.pem"],
                     ["--cert", f"{c}/client.p12", "--password", "atakatak", "--ca", f"{c}/truststore.p12"]):
            proc, listener = self.tls(*args)
            self.assertEqual(proc.returncode, 0, proc.stderr)
            self.assertEqual(listener.events, self.expected, args)
            self.assertEqual(listener.peer_names, ["tnav-client"])

    def test_tls_refusals(self):
        c = self.certs
        # The server's certificate is not signed by the CA given: refused at once.
        proc, listener = self.tls("--cert", f"{c}/client.pem", "--key", f"{c}/client.key", "--ca", f"{c}/other-ca.pem")
        self.assertEqual(proc.returncode, 1)
        self.assertIn("certificate", proc.stderr)
        self.assertEqual(listener.events, [])
        # No client certificate: the server that requires one ends the handshake.
        proc, listener = self.tls("--ca", f"{c}/ca.pem")
        self.assertEqual(proc.returncode, 1)
        self.assertEqual(listener.events, [])
        # A wrong PKCS#12 password names the file.
        proc, _ = self.tls("--cert", f"{c}/client.p12", "--password", "wrong", "--ca", f"{c}/ca.pem")
        self.assertEqual(proc.returncode, 1)
        self.assertIn("client.p12", proc.stderr)


if __name__ == "__main__":
    unittest.main()
