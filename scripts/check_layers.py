#!/usr/bin/env python3
"""The layering rules of docs/ARCHITECTURE.md ("Invariants"), checked.

Fails (exit 1, one line per offence) on:
- an #include that runs up a layer: core < proto < wire < server, and
  world and plugins (each on the core alone) beside wire and server; client/, sim/, tools/,
  bench/, fuzz/ on top, never including server/ (bench/ and fuzz/ may
  include the store room, server/store/, for the stored-session codec) nor
  tests/ (bench/ may include tests/support/, the test-only models it
  measures against);
- an include across the server's rooms that docs/ARCHITECTURE.md does not
  allow (the store and the lower rooms never include the edge or the top
  folder; the store includes no other room);
- the core including gRPC, protobuf or a generated message;
- a citation of the design brief this repository does not contain
  (the word DESIGN followed by a section sign).

Usage: check_layers.py [REPOSITORY_ROOT]   (default: this script's parent's)
       check_layers.py --self-test          (a made-up tree with one offence
                                             of each kind must fail, naming
                                             each; a clean one must pass)
"""

import pathlib
import re
import subprocess
import sys
import tempfile

ROOT = pathlib.Path(__file__).resolve().parents[1]

# What a folder of the project may include, by the first part of the path
# of an included header. "rbplan" and "grpc" are the generated protos.
LAYER_OF_INCLUDE = {
    "core": "core",
    "rbplan": "proto",
    "grpc": "proto",
    "wire": "wire",
    "world": "world",
    "plugins": "plugins",
    "server": "server",
    "client": "client",
    "sim": "client",
    "tools": "client",
    "bench": "client",
    "fuzz": "client",
    "tests": "tests",
}
ALLOWED = {
    "core": {"core"},
    "proto": {"proto"},
    "wire": {"core", "proto", "wire"},
    "world": {"core", "world"},
    "plugins": {"core", "plugins"},
    "server": {"core", "proto", "wire", "plugins", "server"},
    "client": {"core", "proto", "wire", "world", "plugins", "client"},
    "tests": None,  # everything
}
# The server's rooms and what each may include of server/ (besides itself).
ROOM_ALLOWED = {
    "store": set(),
    "auth": set(),
    "metrics": set(),
    "scheduling": {"metrics"},
    "admission": {"auth", "metrics", "store"},
    "work": {"admission", "auth", "metrics", "scheduling", "store"},
    "network": {"admission", "auth", "metrics", "scheduling", "store", "work", "top"},
    "top": {"admission", "auth", "metrics", "network", "scheduling", "store", "work", "top"},
}
SOURCE_SUFFIXES = {".h", ".cc", ".cpp", ".proto"}
INCLUDE = re.compile(r'^\s*#\s*include\s+"([^"]+)"')
ANGLE_INCLUDE = re.compile(r"^\s*#\s*include\s+<([^>]+)>")
BRIEF_CITATION = re.compile("DES" + "IGN" + r"\s*(§|'s\b)")


def layer_of_file(path: pathlib.PurePosixPath) -> str:
    top = path.parts[0]
    if top in ("core", "wire", "world", "plugins", "server", "tests"):
        return top
    if top == "proto":
        return "proto"
    return "client"


def room_of(parts) -> str:
    # server/<room>/file or server/file (the top folder).
    return parts[1] if len(parts) > 2 else "top"


def tracked_files():
    out = subprocess.run(["git", "-C", str(ROOT), "ls-files"], check=True, capture_output=True,
                         text=True).stdout
    return [pathlib.PurePosixPath(line) for line in out.splitlines() if line]


def check() -> list:
    problems = []
    for path in tracked_files():
        full = ROOT / path
        if not full.is_file():
            continue
        try:
            text = full.read_text(encoding="utf-8")
        except (UnicodeDecodeError, OSError):
            continue
        if path.name != "check_layers.py" and BRIEF_CITATION.search(text):
            for number, line in enumerate(text.splitlines(), 1):
                if BRIEF_CITATION.search(line):
                    problems.append(f"{path}:{number}: cites the design brief, which this "
                                    "repository does not hold; cite the paper's algorithm line "
                                    "or docs/ARCHITECTURE.md")
        if path.suffix not in SOURCE_SUFFIXES or path.parts[0] in ("build",):
            continue
        layer = layer_of_file(path)
        for number, line in enumerate(text.splitlines(), 1):
            angle = ANGLE_INCLUDE.match(line)
            if angle and layer == "core" and re.match(r"(grpc|grpcpp|google/protobuf)", angle.group(1)):
                problems.append(f"{path}:{number}: the core includes <{angle.group(1)}> "
                                "(core is free of gRPC and protobuf)")
            match = INCLUDE.match(line)
            if not match:
                continue
            header = pathlib.PurePosixPath(match.group(1))
            target = LAYER_OF_INCLUDE.get(header.parts[0])
            if target is None:
                continue  # a third-party header in quotes, or generated elsewhere
            allowed = ALLOWED[layer]
            if allowed is not None and target not in allowed:
                if (layer == "client" and path.parts[0] in ("bench", "fuzz")
                        and header.parts[:2] == ("server", "store")):
                    pass
                elif (layer == "client" and path.parts[0] == "bench"
                      and header.parts[:2] == ("tests", "support")):
                    pass  # the test-only twins a benchmark measures a model against
                else:
                    problems.append(f"{path}:{number}: {layer} includes {header} ({target}): "
                                    "an include that runs up or across a layer")
            if layer == "server" and target == "server":
                room = room_of(path.parts)
                included_room = room_of(header.parts)
                if included_room != room and included_room not in ROOM_ALLOWED.get(room, set()):
                    problems.append(f"{path}:{number}: the server's {room} room includes "
                                    f"{header} (the {included_room} room)")
    return problems


def self_test() -> int:
    """A made-up tree: each offence must be found, a clean tree must pass."""
    global ROOT
    offences = {
        "core/a.h": '#include "wire/x.h"\n',
        "core/b.h": "#include <grpcpp/grpcpp.h>\n",
        "wire/c.h": '#include "server/x.h"\n',
        "world/d.h": '#include "wire/x.h"\n',
        "plugins/i.h": '#include "server/x.h"\n',
        "core/j.h": '#include "plugins/x.h"\n',
        "server/store/e.h": '#include "server/network/x.h"\n',
        "server/scheduling/f.h": '#include "server/session_manager.h"\n',
        "client/g.h": '#include "server/session_manager.h"\n',
        "sim/k.cc": '#include "tests/support/x.h"\n',
        "sim/h.cc": "// see " + "DES" + "IGN" + " §3.1\n",
    }
    clean = {
        "core/ok.h": '#include "core/other.h"\n',
        "server/network/ok.h": '#include "server/session_manager.h"\n#include "wire/x.h"\n',
        "fuzz/ok.cc": '#include "server/store/codec.h"\n',
        "bench/ok.cc": '#include "tests/support/twin.h"\n',
        "tests/ok.cc": '#include "server/network/x.h"\n',
    }
    failures = 0
    for files, expected in ((offences, set(offences)), (clean, set())):
        with tempfile.TemporaryDirectory() as directory:
            ROOT = pathlib.Path(directory)
            subprocess.run(["git", "init", "-q", directory], check=True)
            for name, text in files.items():
                (ROOT / name).parent.mkdir(parents=True, exist_ok=True)
                (ROOT / name).write_text(text)
            subprocess.run(["git", "-C", directory, "add", "."], check=True)
            found = {problem.split(":")[0] for problem in check()}
            if found != expected:
                failures += 1
                print(f"check_layers self-test: expected offences in {sorted(expected)}, "
                      f"found {sorted(found)}")
    print("check_layers self-test:", "failed" if failures else "every offence found, clean tree passes")
    return 1 if failures else 0


def main() -> int:
    global ROOT
    if len(sys.argv) > 1 and sys.argv[1] == "--self-test":
        return self_test()
    if len(sys.argv) > 1:
        ROOT = pathlib.Path(sys.argv[1])
    problems = check()
    for problem in problems:
        print(problem)
    if problems:
        print(f"check_layers: {len(problems)} offence(s); see docs/ARCHITECTURE.md, Invariants")
        return 1
    print("check_layers: every include keeps to its layer and room; no citation of the brief")
    return 0


if __name__ == "__main__":
    sys.exit(main())
