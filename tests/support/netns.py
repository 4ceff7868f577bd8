"""Network namespaces a test makes and removes itself (tests/cluster/partition_test.py).

    with Namespaces("rbp") as spaces:
        replica = spaces.add("r0")      # its own namespace, a veth pair to this one
        replica.peer, replica.address   # this namespace's end, the namespace's end
        replica.prefix                  # ["ip", "netns", "exec", NAME]: runs a command in it
        replica.cut(replica.peer, 6379) # nftables drops TCP to and from that address:port
        replica.heal()

Each namespace gets a /30 of 10.0.0.0/8 chosen by this process' id (so two
runs at once do not meet) and a veth pair: `peer` in the calling namespace,
`address` inside, so a process in either reaches the other directly (no
forwarding, no routes changed here). The names carry the pid too; close()
(the `with` block's end, a finally) deletes the namespaces, which deletes
their veth pairs and rules. unavailable() says why namespaces cannot be made
here (not root, no `ip`/`nft`, no netns support), for a test to skip.
"""

from __future__ import annotations

import ipaddress
import itertools
import os
import shutil
import subprocess
from typing import List, Optional

TIMEOUT_S = 10.0


def _run(*command: str) -> None:
    result = subprocess.run(command, capture_output=True, text=True, timeout=TIMEOUT_S)
    if result.returncode != 0:
        raise RuntimeError(f"{' '.join(command)}: exit {result.returncode}: "
                           f"{result.stderr.strip()}")


def unavailable() -> Optional[str]:
    """None when namespaces, veth pairs and nftables work here; else the reason."""
    if os.geteuid() != 0:
        return "network namespaces need root"
    for tool in ("ip", "nft"):
        if shutil.which(tool) is None:
            return f"no `{tool}` on PATH"
    try:
        with Namespaces("rbq") as spaces:
            space = spaces.add("x")
            space.cut(space.peer, 1)
            space.heal()
    except (OSError, RuntimeError, subprocess.TimeoutExpired) as error:
        return f"cannot make a network namespace with a veth pair and nftables rules: {error}"
    return None


class Namespace:
    def __init__(self, name: str, device: str, subnet: ipaddress.IPv4Network):
        self.name = name
        hosts = list(subnet.hosts())
        self.peer, self.address = str(hosts[0]), str(hosts[1])
        self.prefix = ["ip", "netns", "exec", name]
        _run("ip", "netns", "add", name)
        inner = device + "n"
        _run("ip", "link", "add", device, "type", "veth", "peer", "name", inner)
        _run("ip", "link", "set", inner, "netns", name)
        _run("ip", "addr", "add", f"{self.peer}/{subnet.prefixlen}", "dev", device)
        _run("ip", "link", "set", device, "up")
        self._in("ip", "addr", "add", f"{self.address}/{subnet.prefixlen}", "dev", inner)
        self._in("ip", "link", "set", inner, "up")
        self._in("ip", "link", "set", "lo", "up")
        self.cuts = 0

    def _in(self, *command: str) -> None:
        _run(*self.prefix, *command)

    def cut(self, address: str, port: int, serving: bool = False) -> None:
        """Drops every TCP packet between this namespace and `address` on `port`
        (both ways; nothing answered, like a pulled cable): address:port is
        the far end's, or with `serving` the port is this namespace's own (the
        far end is a client of it). heal() undoes every cut."""
        outgoing, incoming = ("sport", "dport") if serving else ("dport", "sport")
        self._in("nft", "add", "table", "inet", "partition")
        for hook, match in (("output", f"ip daddr {address} tcp {outgoing} {port}"),
                            ("input", f"ip saddr {address} tcp {incoming} {port}")):
            self._in("nft", "add", "chain", "inet", "partition", hook,
                     f"{{ type filter hook {hook} priority 0 ; }}")
            self._in("nft", f"add rule inet partition {hook} {match} drop")
        self.cuts += 1

    def heal(self) -> None:
        self._in("nft", "delete", "table", "inet", "partition")

    def delete(self) -> None:
        # The veth pair and the rules go with the namespace.
        subprocess.run(["ip", "netns", "delete", self.name], capture_output=True,
                       timeout=TIMEOUT_S)


# Numbers the Namespaces sets a process makes (names and subnets unique).
_SETS = itertools.count()


class Namespaces:
    """The namespaces of one test run, all deleted by close()."""

    def __init__(self, tag: str):
        # Fresh names and addresses for each set of this process: the kernel
        # deletes a namespace's veth pair asynchronously, so the previous
        # set's may still exist when the next check starts.
        sequence = next(_SETS) % 16
        self.tag = f"{tag}{os.getpid()}{chr(ord('a') + sequence)}"
        # A /22 of 10/8 per process, a /26 of it per set: 16 namespaces of a
        # /30 each.
        base = (int(ipaddress.IPv4Address("10.0.0.0")) + (os.getpid() % (1 << 14)) * 1024
                + sequence * 64)
        self._subnets = ipaddress.IPv4Network(f"{ipaddress.IPv4Address(base)}/26").subnets(
            new_prefix=30)
        self.spaces: List[Namespace] = []

    def add(self, label: str) -> Namespace:
        index = len(self.spaces)
        try:
            space = Namespace(f"{self.tag}-{label}", f"{self.tag}v{index}",
                              next(self._subnets))
        except BaseException:
            # Half made: remove what exists under the name.
            subprocess.run(["ip", "netns", "delete", f"{self.tag}-{label}"],
                           capture_output=True, timeout=TIMEOUT_S)
            subprocess.run(["ip", "link", "delete", f"{self.tag}v{index}"],
                           capture_output=True, timeout=TIMEOUT_S)
            raise
        self.spaces.append(space)
        return space

    def close(self) -> None:
        for space in self.spaces:
            space.delete()
        self.spaces.clear()

    def __enter__(self) -> "Namespaces":
        return self

    def __exit__(self, *_exc) -> None:
        self.close()
