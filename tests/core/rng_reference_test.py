#!/usr/bin/python3
"""Rng (core/math/rng.h) against an independent implementation of what it
specifies: splitmix64 seeding, xoshiro256++ (Blackman & Vigna), and the
256-layer ziggurat with the layer from the low 8 bits and a signed uniform
from the top 53 bits of one draw, the wedge test and Marsaglia's tail.
The tables are recomputed here from R and V in 50-digit decimals
(scripts/make_ziggurat_tables.py's edges()) and must equal the header's
literals too.

    rng_reference_test.py --dump PATH-TO-rbplan_rng_dump --header core/math/ziggurat_tables.h

Exits 0 when every word and every normal of several seeds matches bit for bit.
"""
import argparse
import math
import os
import re
import subprocess
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..",
                                "scripts"))
import make_ziggurat_tables  # noqa: E402

MASK = (1 << 64) - 1


def splitmix64(x):
    x = (x + 0x9E3779B97F4A7C15) & MASK
    z = x
    z = ((z ^ (z >> 30)) * 0xBF58476D1CE4E5B9) & MASK
    z = ((z ^ (z >> 27)) * 0x94D049BB133111EB) & MASK
    return x, z ^ (z >> 31)


def rotl(x, k):
    return ((x << k) | (x >> (64 - k))) & MASK


class Reference:
    def __init__(self, seed, edge, ratio, tail_start):
        self.s = []
        x = seed
        for _ in range(4):
            x, word = splitmix64(x)
            self.s.append(word)
        self.edge, self.ratio, self.r = edge, ratio, tail_start

    def next_u64(self):
        s = self.s
        result = (rotl((s[0] + s[3]) & MASK, 23) + s[0]) & MASK
        t = (s[1] << 17) & MASK
        s[2] ^= s[0]
        s[3] ^= s[1]
        s[1] ^= s[2]
        s[0] ^= s[3]
        s[2] ^= t
        s[3] = rotl(s[3], 45)
        return result

    def uniform(self):
        return (self.next_u64() >> 11) * 2.0 ** -53

    def uniform_open(self):
        return ((self.next_u64() >> 11) + 0.5) * 2.0 ** -53

    def normal(self):
        while True:
            bits = self.next_u64()
            layer = bits & 0xFF
            signed = bits - (1 << 64) if bits >> 63 else bits
            u = float(signed >> 11) * 2.0 ** -52
            x = u * self.edge[layer]
            if abs(u) < self.ratio[layer]:
                return x
            if layer == 0:
                while True:
                    excess = -math.log(self.uniform_open()) / self.r
                    exponential = -math.log(self.uniform_open())
                    if not 2.0 * exponential < excess * excess:
                        break
                return -(self.r + excess) if u < 0.0 else self.r + excess
            e, n = self.edge[layer], self.edge[layer + 1]
            below = math.exp(-0.5 * (e * e - x * x))
            above = math.exp(-0.5 * (n * n - x * x))
            if below + self.uniform() * (above - below) < 1.0:
                return x


def header_literals(path, name):
    text = open(path).read()
    block = re.search(name + r"\[[^\]]*\] = \{(.*?)\};", text, re.S).group(1)
    return [float.fromhex(v.strip()) for v in block.split(",") if v.strip()]


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--dump", required=True)
    parser.add_argument("--header", required=True)
    args = parser.parse_args()
    decimal_edges = make_ziggurat_tables.edges()
    edge = [float(x) for x in decimal_edges]
    ratio = [float(decimal_edges[i + 1] / decimal_edges[i]) for i in range(256)]
    tail_start = float(make_ziggurat_tables.R)
    failures = 0
    if header_literals(args.header, "kEdge") != edge or \
            header_literals(args.header, "kInnerRatio") != ratio:
        print("FAIL: the header's tables are not the ones R and V define")
        failures += 1
    count = 200000
    for seed in (0, 1, 2024, 2 ** 63 + 12345):
        out = subprocess.run([args.dump, str(seed), str(count)], capture_output=True, text=True,
                             timeout=120, check=True).stdout.split("\n")
        words, normals = Reference(seed, edge, ratio, tail_start), \
            Reference(seed, edge, ratio, tail_start)
        tails = wedges = 0
        for i in range(count):
            word_hex, normal_hex = out[i].split()
            word, value = int(word_hex, 16), float.fromhex(normal_hex)
            expected_word, expected = words.next_u64(), normals.normal()
            if word != expected_word or value != expected:
                print(f"FAIL: seed {seed}, draw {i}: C++ {word_hex} {value!r}, "
                      f"reference {expected_word:016x} {expected!r}")
                failures += 1
                break
            tails += abs(expected) >= tail_start
            wedges += abs(expected) < tail_start and 0 < abs(expected)
        print(f"seed {seed}: {count} words and normals identical ({tails} from the tail)")
    print("rng_reference_test: " + ("FAILED" if failures else "passed"))
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
