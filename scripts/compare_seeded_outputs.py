#!/usr/bin/python3
"""Compares two trees of seeded outputs written by compare_seeded_outputs.sh.

    /usr/bin/python3 scripts/compare_seeded_outputs.py OLD_OUT_DIR NEW_OUT_DIR

Every regular file under OLD_OUT_DIR/outputs must exist under NEW_OUT_DIR/outputs
and vice versa. Each pair is normalized by the same function (the fields below
that legitimately differ between two runs of the very same binaries are replaced
by "<masked>", and nothing else is touched) and then compared byte for byte.
Prints one line per file; exit 0 when every file is identical, 1 naming the
first differing file (in sorted path order) and its first differing line, 2 on
a usage error.

The masks (why each field is nondeterministic):

* rbplan-experiments CSVs (sim/experiments/*.cc, CsvTable): every wall-clock
  column (median_ms, mean_ms, us_per_particle, mean_plan_ms, reference_ms,
  *_ms_to_match) and what is derived from one (how / speedup / time ratios:
  TimeToReach sorts and interpolates over measured ms). For the experiments
  driven by a time budget (reward_vs_time, equal_time) the iterations a plan
  gets depend on the machine, so every outcome column is masked too and only
  the structure (labels, budgets, caps, episode counts, upper bounds) is
  compared.
* rbplan-sim CSVs (sim/sim_csv.cc): plan_ms (the server's search time),
  call_ms (the client's round trip), mean_plan_ms, wall_s, and session (a
  fresh random 128-bit id "sessions/sim-<32 hex>" per episode,
  sim/remote_episode.cc).
* rbplan-sim / rbplan-episode stdout (sim/sim_report.cc, sim/episode_main.cc):
  the trailing plan_ms column of step lines, mean_plan_ms=, the summary's
  "in X s" and "plan time X ms", and the server address 127.0.0.1:<port>
  (the port is picked by the OS per run).
* viewer pages (--html, client/viewer/viewer_document.cc): the JSON fields
  "plan_ms" and "call_ms", sim session ids, and the server address in the
  title. The page is compared with a newline inserted after every ',' of the
  embedded JSON (the same on both sides, so still an exact comparison) to give
  a useful "line" for a difference.
"""

import os
import re
import sys

MASK = "<masked>"

# CSV columns masked by file name (basename).
TIMING = ["median_ms", "mean_ms", "us_per_particle"]
REWARD_OUTCOME = ["mean_return", "se_return", "goal_rate", "obstacle_rate", "mean_steps",
                  "mean_plan_ms", "mean_iterations"]
COMPARISON_OUTCOME = ["mean_return", "se_return", "goal_rate", "obstacle_rate", "mean_plan_ms",
                      "mean_update_ms", "mean_step_ms", "mean_iterations", "diff_vs_reference",
                      "se_diff"]
# The paired differences pooled over maps at equal time (map_experiments.cc):
# every column past the design (maps, budget, planners, seeds) follows from
# time-budgeted plans.
POOLED_OUTCOME = ["rb_minus_arm", "se_rb_minus_arm", "arm_step_ms", "reference_step_ms",
                  "arm_goal_rate", "reference_goal_rate"]
CSV_MASKS = {
    # rbplan-experiments
    "table1.csv": TIMING,
    "reward_vs_iterations.csv": ["mean_plan_ms"],
    "reward_vs_time.csv": REWARD_OUTCOME,  # time-budgeted: structure only
    "speedup.csv": ["reference_ms", "other_ms_to_match", "how",
                    "time_ratio_other_over_reference"],
    "equal_time_maps.csv": COMPARISON_OUTCOME,  # time-budgeted: structure only
    "equal_time_pooled.csv": POOLED_OUTCOME,  # time-budgeted: structure only
    "speedup_curves.csv": ["mean_plan_ms"],
    "speedup_equal_reward.csv": ["reference_ms", "pomcpow_ms_to_match", "how", "speedup"],
    "presets_maps.csv": ["mean_plan_ms"],
    "ess.csv": [],
    "nees.csv": [],
    "nees_summary.csv": [],
    "root_q_actions.csv": [],
    "root_q_summary.csv": [],
}
# rbplan-sim CSVs are named *.steps.csv / *.episodes.csv by the shell script.
SIM_STEP_MASKS = ["plan_ms", "call_ms"]
SIM_EPISODE_MASKS = ["mean_plan_ms", "wall_s", "session"]

ADDRESS_RE = re.compile(r"127\.0\.0\.1:\d+")
SESSION_RE = re.compile(r"sim-[0-9a-f]{32}")


def mask_text_common(text):
    text = ADDRESS_RE.sub("127.0.0.1:" + MASK, text)
    return SESSION_RE.sub("sim-" + MASK, text)


def csv_records(text):
    """Splits CSV text into records of raw field strings (RFC 4180 quoting kept
    verbatim), with the 1-based line each record starts on."""
    records = []
    fields, field, in_quotes, line, start_line = [], [], False, 1, 1
    i, n = 0, len(text)
    while i < n:
        c = text[i]
        if in_quotes:
            field.append(c)
            if c == '"':
                if i + 1 < n and text[i + 1] == '"':
                    field.append('"')
                    i += 1
                else:
                    in_quotes = False
            elif c == "\n":
                line += 1
        elif c == '"':
            field.append(c)
            in_quotes = True
        elif c == ",":
            fields.append("".join(field))
            field = []
        elif c == "\n":
            fields.append("".join(field))
            records.append((start_line, fields))
            fields, field = [], []
            line += 1
            start_line = line
        else:
            field.append(c)
        i += 1
    if field or fields:
        fields.append("".join(field))
        records.append((start_line, fields))
        records.append((line, ["<no newline at end of file>"]))
    return records


def normalize_csv(text, masked_columns):
    """Lines (line number, text) with the named columns masked. The header
    selects the columns; a row shorter than the header keeps what it has."""
    records = csv_records(text)
    if not records:
        return [], []
    header = records[0][1]
    indices = [i for i, name in enumerate(header) if name in masked_columns]
    missing = [name for name in masked_columns if name not in header]
    lines = []
    for k, (number, fields) in enumerate(records):
        if k > 0:
            fields = [MASK if i in indices else f for i, f in enumerate(fields)]
        lines.append((number, mask_text_common(",".join(fields))))
    return lines, missing


# Step lines end in a fixed-width plan_ms column: the padding goes with it.
STEP_LINE_RE = re.compile(r"^(\s*\d+\s+\d+\s.*\S)\s+\S+$")  # sim: "  ep step ... plan_ms"
EPISODE_STEP_LINE_RE = re.compile(r"^(\s*\d+\s+[a-z][a-z-]*\s.*\S)\s+\S+$")  # episode: "step action ..."
MEAN_PLAN_RE = re.compile(r"mean_plan_ms=\S+")
SUMMARY_TIME_RE = re.compile(r"^(summary: \d+ episodes? in )\S+( s)$")
PLAN_TIME_RE = re.compile(r"plan time \S+ ms")


def normalize_stdout(text, program):
    lines = []
    for number, line in enumerate(text.split("\n"), start=1):
        if program == "sim":
            line = STEP_LINE_RE.sub(lambda m: m.group(1) + " " + MASK, line)
            line = SUMMARY_TIME_RE.sub(lambda m: m.group(1) + MASK + m.group(2), line)
            line = PLAN_TIME_RE.sub("plan time " + MASK + " ms", line)
        elif program == "episode":
            line = EPISODE_STEP_LINE_RE.sub(lambda m: m.group(1) + " " + MASK, line)
        line = MEAN_PLAN_RE.sub("mean_plan_ms=" + MASK, line)
        lines.append((number, mask_text_common(line)))
    return lines


JSON_NUMBER = r"(?:-?[0-9][0-9.eE+-]*|null|NaN|-?Infinity|\"[^\"]*\")"
HTML_FIELD_RE = re.compile(r"(\"(?:plan_ms|call_ms)\":)" + JSON_NUMBER)
DATA_TAG = '<script id="episode-data" type="application/json">'


def normalize_html(text):
    start = text.find(DATA_TAG)
    if start < 0:
        return [(n, l) for n, l in enumerate(mask_text_common(text).split("\n"), start=1)]
    start += len(DATA_TAG)
    end = text.find("</script>", start)
    if end < 0:
        end = len(text)
    data = HTML_FIELD_RE.sub(lambda m: m.group(1) + '"' + MASK + '"', text[start:end])
    data = mask_text_common(data).replace(",", ",\n")
    whole = text[:start] + "\n" + data + "\n" + text[end:]
    return [(n, l) for n, l in enumerate(whole.split("\n"), start=1)]


def normalize(path, rel):
    """Returns (lines, note, missing mask columns)."""
    with open(path, "rb") as f:
        raw = f.read()
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError:
        text = raw.decode("latin-1")
    base = os.path.basename(rel)
    if base.endswith(".steps.csv"):
        lines, missing = normalize_csv(text, SIM_STEP_MASKS)
        return lines, "masked " + ",".join(SIM_STEP_MASKS), missing
    if base.endswith(".episodes.csv"):
        lines, missing = normalize_csv(text, SIM_EPISODE_MASKS)
        return lines, "masked " + ",".join(SIM_EPISODE_MASKS), missing
    if base in CSV_MASKS:
        masks = CSV_MASKS[base]
        lines, missing = normalize_csv(text, masks)
        return lines, ("masked " + ",".join(masks)) if masks else "exact", missing
    if base.endswith(".csv"):
        lines, missing = normalize_csv(text, [])
        return lines, "exact (no mask rule for this CSV)", missing
    if base.endswith(".html"):
        return normalize_html(text), "masked plan_ms,call_ms,session,address", []
    if base.endswith(".stdout"):
        program = rel.split(os.sep)[0]  # "sim" or "episode": the shell script's layout
        return normalize_stdout(text, program), "masked timings,address", []
    return [(n, l) for n, l in enumerate(text.split("\n"), start=1)], "exact", []


def files_under(root):
    found = []
    for directory, _, names in os.walk(root):
        for name in names:
            full = os.path.join(directory, name)
            found.append(os.path.relpath(full, root))
    return sorted(found)


def excerpts(old, new, width=100):
    """The two lines around their first differing character (whole when short)."""
    if old is None or new is None or (len(old) <= 2 * width and len(new) <= 2 * width):
        return old, new
    at = next((i for i, (a, b) in enumerate(zip(old, new)) if a != b), min(len(old), len(new)))
    start = max(0, at - width // 2)
    cut = lambda line: ("..." if start > 0 else "") + line[start:start + width] + (
        "..." if start + width < len(line) else "")
    return cut(old), cut(new)


def differing_column(rel, header, old, new):
    """For a CSV row: which column differs first."""
    if not rel.endswith(".csv") or old is None or new is None or header is None:
        return ""
    names = csv_records(header + "\n")[0][1]
    a, b = csv_records(old + "\n")[0][1], csv_records(new + "\n")[0][1]
    for i in range(max(len(a), len(b))):
        if i >= len(a) or i >= len(b) or a[i] != b[i]:
            name = names[i] if i < len(names) else f"#{i + 1} (beyond the header)"
            return f", column {name}"
    return ""


def main(argv):
    if len(argv) != 3:
        print(__doc__.split("\n\n")[1], file=sys.stderr)
        return 2
    old_root = os.path.join(argv[1], "outputs")
    new_root = os.path.join(argv[2], "outputs")
    for root in (old_root, new_root):
        if not os.path.isdir(root):
            print(f"compare: {root} is not a directory", file=sys.stderr)
            return 2
    old_files, new_files = files_under(old_root), files_under(new_root)
    first = None
    differing = 0
    warnings = []
    # The exit statuses first: a program that failed explains the files after it.
    for rel in sorted(set(old_files) | set(new_files), key=lambda r: (r != "exit_status.txt", r)):
        if rel not in new_files or rel not in old_files:
            side = "NEW" if rel not in new_files else "OLD"
            print(f"DIFFERS   {rel}: missing on the {side} side")
            differing += 1
            first = first or (rel, 0, f"the file is missing on the {side} side")
            continue
        old_lines, note, old_missing = normalize(os.path.join(old_root, rel), rel)
        new_lines, _, new_missing = normalize(os.path.join(new_root, rel), rel)
        for name in sorted(set(old_missing) & set(new_missing)):
            warnings.append(f"warning: {rel}: mask column {name} is not in the header "
                            "(stale rule in compare_seeded_outputs.py?)")
        diff_at = None
        for k in range(max(len(old_lines), len(new_lines))):
            o = old_lines[k] if k < len(old_lines) else None
            n = new_lines[k] if k < len(new_lines) else None
            if o is None or n is None or o[1] != n[1]:
                diff_at = (o, n)
                break
        if diff_at is None:
            data_lines = sum(1 for _, line in old_lines if line != "")
            print(f"identical {rel}: {data_lines} lines ({note})")
            continue
        differing += 1
        o, n = diff_at
        number = (o or n)[0]
        header = old_lines[0][1] if old_lines else None
        column = differing_column(rel, header, o and o[1], n and n[1]) if number != 1 else ""
        shown_old, shown_new = excerpts(o and o[1], n and n[1])
        detail = (f"line {number}{column}:\n"
                  f"    OLD: {shown_old if o else '<end of file>'}\n"
                  f"    NEW: {shown_new if n else '<end of file>'}")
        print(f"DIFFERS   {rel}: first difference at {detail}")
        first = first or (rel, number, detail)
    for w in warnings:
        print(w)
    total = len(set(old_files) | set(new_files))
    if first is not None:
        print(f"compare: {differing} of {total} files differ; first: {first[0]} "
              + (first[2].split(":")[0] if first[1] else f"({first[2]})"))
        return 1
    print(f"compare: all {total} files identical (after masking the nondeterministic fields)")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
