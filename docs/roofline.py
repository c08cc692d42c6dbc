#!/usr/bin/env python3
"""Instructions, flops, loads, stores and bytes per particle-step of the native engine,
counted by callgrind (the roofline of docs/performance.md).

Two profiles of the same scene at two lengths are differenced, so that set-up, settling and
output are not counted; only the engine's functions (names containing `dem::`) are summed.
Each instruction is classed by its mnemonic in the binary's disassembly: flops are add, sub,
mul, div and sqrt (a packed one counts 2); bytes are each load and store times its operand size.

    for s in 0.05 0.1; do
      valgrind --tool=callgrind --dump-instr=yes --compress-pos=no --compress-strings=no \\
        --cache-sim=yes --callgrind-out-file=cg.$s \\
        target/release/bilayer bench s46 --seconds $s --repeats 1 --throughput-runs 0 > bench.$s
    done
    python3 docs/roofline.py target/release/bilayer cg.0.05 bench.0.05 cg.0.1 bench.0.1

The particle-steps of each profile are read from its bench output (mobile x steps).
"""
import collections
import re
import subprocess
import sys

FLOP1 = {"addsd", "subsd", "mulsd", "divsd", "sqrtsd"}
FLOP2 = {"addpd", "subpd", "mulpd", "divpd", "sqrtpd"}
DIVSQRT = {"divsd", "sqrtsd", "divpd", "sqrtpd"}


def engine_costs(profile, binary_name):
    """Ir, Dr, Dw by instruction address, summed over the engine's functions."""
    cost = collections.defaultdict(lambda: [0, 0, 0])
    ob = fn = None
    after_calls = False
    for line in open(profile):
        if line.startswith("ob="):
            ob = line[3:].strip()
        elif line.startswith("fn="):
            fn = line[3:].strip()
        elif line.startswith("calls="):
            after_calls = True  # the next cost line is the call's inclusive cost
        elif line.startswith("0x"):
            if after_calls:
                after_calls = False
                continue
            if ob is None or not ob.endswith(binary_name) or "dem::" not in fn:
                continue
            fields = line.split()
            values = [int(x) for x in fields[2:5]] + [0, 0, 0]
            c = cost[int(fields[0], 16)]
            for k in range(3):
                c[k] += values[k]
    return cost


def disassembly(binary):
    """Mnemonic and operands by address."""
    out = subprocess.run(["objdump", "-d", "--no-show-raw-insn", binary],
                         capture_output=True, text=True, check=True).stdout
    table = {}
    for line in out.splitlines():
        m = re.match(r"\s*([0-9a-f]+):\s+(\S+)\s*(.*)", line)
        if m:
            table[int(m.group(1), 16)] = (m.group(2), m.group(3))
    return table


def operand_bytes(mnemonic, operands):
    """Bytes one memory access of this instruction moves (x86-64, AT&T syntax)."""
    if mnemonic.endswith(("pd", "ps")) or mnemonic in ("movdqu", "movdqa"):
        return 16
    if mnemonic.endswith("sd") or mnemonic == "movq":
        return 8
    if mnemonic.endswith("ss") or mnemonic == "movd":
        return 4
    byte_mnemonic = mnemonic.startswith(("movzb", "movsb")) or mnemonic in (
        "movb", "cmpb", "testb", "andb", "orb", "addb", "subb")
    if byte_mnemonic or re.search(r"%[a-d]l\b|%[sd]il\b|%r\d+b\b", operands):
        return 1
    if re.search(r"%r[a-z0-9]+\b", operands) and not re.search(r"%r\d+[dw]\b", operands):
        return 8
    return 4


def totals(cost, table):
    t = collections.Counter()
    for address, (ir, dr, dw) in cost.items():
        mnemonic, operands = table.get(address, ("?", ""))
        size = operand_bytes(mnemonic, operands)
        t["instructions"] += ir
        t["flops"] += ir * (1 if mnemonic in FLOP1 else 2 if mnemonic in FLOP2 else 0)
        t["div+sqrt"] += ir if mnemonic in DIVSQRT else 0
        t["loads"] += dr
        t["stores"] += dw
        t["bytes loaded"] += dr * size
        t["bytes stored"] += dw * size
    return t


def particle_steps(bench_output):
    """mobile x steps of the native row of a `bilayer bench` table."""
    for line in open(bench_output):
        fields = line.split()
        if fields and fields[0] == "native":
            numbers = [f for f in fields if re.fullmatch(r"\d+", f)]
            return int(numbers[0]) * int(numbers[1])
    sys.exit(f"{bench_output}: no native row")


def main():
    if len(sys.argv) != 6:
        sys.exit(__doc__)
    binary, cg_short, bench_short, cg_long, bench_long = sys.argv[1:]
    table = disassembly(binary)
    name = binary.split("/")[-1]
    short = totals(engine_costs(cg_short, name), table)
    long = totals(engine_costs(cg_long, name), table)
    steps = particle_steps(bench_long) - particle_steps(bench_short)
    if steps <= 0:
        sys.exit("the second profile must be the longer run")
    print(f"per particle-step ({steps} particle-steps differenced):")
    for key in long:
        print(f"  {key:13s} {(long[key] - short[key]) / steps:8.2f}")


if __name__ == "__main__":
    main()
