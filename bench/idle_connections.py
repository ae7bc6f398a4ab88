#!/usr/bin/env python3
"""Idle connections against a running `tava serve` (bench/README.md, "Idle connections"): opens PER_ADDRESS
connections from each of ADDRESSES loopback addresses (127.0.0.2, ...; TLS: each handshake completed), keeps
them idle, then reports the server's resident memory (VmRSS of --pid), how many it still holds, and how long a
new participant from another address takes to enrol (a fresh connection, as a browser would).

  bench/idle_connections.py --port P --pid PID [--tls] [--addresses 40] [--per-address 250] [--study ID]
"""
import argparse
import http.client
import resource
import socket
import ssl
import time


def rss_mb(pid):
    with open(f"/proc/{pid}/status") as f:
        for line in f:
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) / 1024.0
    return float("nan")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--port", type=int, required=True)
    ap.add_argument("--pid", type=int, required=True)
    ap.add_argument("--tls", action="store_true")
    ap.add_argument("--addresses", type=int, default=40)
    ap.add_argument("--per-address", type=int, default=250)
    ap.add_argument("--study", default="exp2-uninformed")
    a = ap.parse_args()
    soft, hard = resource.getrlimit(resource.RLIMIT_NOFILE)
    resource.setrlimit(resource.RLIMIT_NOFILE, (hard, hard))
    ctx = ssl.create_default_context()
    ctx.check_hostname = False
    ctx.verify_mode = ssl.CERT_NONE
    print(f"server RSS before: {rss_mb(a.pid):.1f} MB")
    held, failed = [], 0
    t0 = time.time()
    for k in range(a.addresses):
        source = f"127.0.0.{k + 2}"
        for _ in range(a.per_address):
            try:
                s = socket.create_connection(("127.0.0.1", a.port), timeout=10, source_address=(source, 0))
                if a.tls:
                    s = ctx.wrap_socket(s, server_hostname="127.0.0.1")
                held.append(s)
            except OSError:
                failed += 1
    opened = time.time() - t0
    time.sleep(2)
    # Those the server closed (evicted) read as closed now.
    alive = 0
    for s in held:
        try:
            s.setblocking(False)
            data = s.recv(1) if not a.tls else s.recv(1)
            if data == b"":
                continue
        except (BlockingIOError, ssl.SSLWantReadError):
            pass
        except OSError:
            continue
        alive += 1
    print(f"opened {len(held)} ({failed} refused) in {opened:.1f} s; still open after 2 s: {alive}")
    print(f"server RSS with them: {rss_mb(a.pid):.1f} MB")
    t1 = time.time()
    if a.tls:
        c = http.client.HTTPSConnection("127.0.0.1", a.port, timeout=10, source_address=("127.0.0.250", 0), context=ctx)
    else:
        c = http.client.HTTPConnection("127.0.0.1", a.port, timeout=10, source_address=("127.0.0.250", 0))
    c.request("POST", f"/api/studies/{a.study}/enroll", body="{}", headers={"Content-Type": "application/json"})
    r = c.getresponse()
    r.read()
    print(f"a new participant's enrolment: {r.status} in {(time.time() - t1) * 1000:.0f} ms")
    for s in held:
        s.close()


if __name__ == "__main__":
    main()
