"""A small fault-injecting TCP proxy for the partition tests (tests/cluster/partition_test.py).

    proxy = FaultProxy(("10.1.0.1", 0), ("127.0.0.1", redis_port), lifetime=120)
    proxy.latency = 0.05          # added before each forwarded chunk, both ways
    proxy.bandwidth = 20_000      # bytes per second per direction of a connection
    proxy.blackhole = True        # connections accepted, bytes read and dropped
    proxy.reset_all()             # every open connection closed with a RST
    proxy.close()

The kernel here has no netem, so slow links are made here: each direction of
each connection is a thread that reads a chunk (at most CHUNK bytes), waits
the latency and the chunk's time at the bandwidth, then writes it on. The
settings are read per chunk, so they change the open connections too. The
proxy ends by itself `lifetime` seconds after it starts (closing everything),
its threads are daemons, and every blocking call has a timeout.
"""

from __future__ import annotations

import socket
import struct
import threading
import time
from typing import List, Optional, Tuple

CHUNK = 4096
POLL_S = 0.2  # how often a blocked thread looks at the proxy's state


class FaultProxy:
    def __init__(self, listen: Tuple[str, int], target: Tuple[str, int],
                 lifetime: float = 300.0):
        self.target = target
        self.latency = 0.0
        self.bandwidth: Optional[float] = None
        self.blackhole = False
        self.connections = 0  # accepted so far
        self.resets = 0
        self._lock = threading.Lock()
        self._open: List[socket.socket] = []
        self._closed = threading.Event()
        self._listener = socket.create_server(listen)
        self._listener.settimeout(POLL_S)
        self.address = self._listener.getsockname()[:2]
        self._deadline = time.monotonic() + lifetime
        self._acceptor = threading.Thread(target=self._accept, daemon=True)
        self._acceptor.start()

    @property
    def host_port(self) -> str:
        return f"{self.address[0]}:{self.address[1]}"

    def _accept(self) -> None:
        try:
            while not self._closed.is_set() and time.monotonic() < self._deadline:
                try:
                    client, _ = self._listener.accept()
                except socket.timeout:
                    continue
                except OSError:
                    break
                try:
                    upstream = socket.create_connection(self.target, timeout=5.0)
                except OSError:
                    client.close()
                    continue
                with self._lock:
                    self.connections += 1
                    self._open += [client, upstream]
                for source, sink in ((client, upstream), (upstream, client)):
                    threading.Thread(target=self._pump, args=(source, sink), daemon=True).start()
        finally:
            self.close()

    def _pump(self, source: socket.socket, sink: socket.socket) -> None:
        source.settimeout(POLL_S)
        sink.settimeout(10.0)
        try:
            while not self._closed.is_set():
                try:
                    data = source.recv(CHUNK)
                except socket.timeout:
                    continue
                if not data:
                    break
                if self.blackhole:
                    continue
                delay = self.latency
                if self.bandwidth:
                    delay += len(data) / self.bandwidth
                if delay > 0 and self._closed.wait(delay):
                    break
                sink.sendall(data)
        except OSError:
            pass  # reset, or closed by the other pump
        finally:
            self._drop(source, reset=False)
            self._drop(sink, reset=False)

    def _drop(self, sock: socket.socket, reset: bool) -> None:
        with self._lock:
            if sock in self._open:
                self._open.remove(sock)
        try:
            if reset:
                # SO_LINGER 0: close() sends a RST, not a FIN; SHUT_RD sends
                # nothing but wakes the pump polling this socket.
                sock.setsockopt(socket.SOL_SOCKET, socket.SO_LINGER, struct.pack("ii", 1, 0))
                sock.shutdown(socket.SHUT_RD)
            else:
                sock.shutdown(socket.SHUT_RDWR)
        except OSError:
            pass
        sock.close()

    def reset_all(self) -> int:
        """Closes every open connection with a RST; returns how many sockets."""
        with self._lock:
            sockets = list(self._open)
            self.resets += 1
        for sock in sockets:
            self._drop(sock, reset=True)
        return len(sockets)

    def close(self) -> None:
        self._closed.set()
        try:
            self._listener.close()
        except OSError:
            pass
        self.reset_all()
