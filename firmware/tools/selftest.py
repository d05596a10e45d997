#!/usr/bin/env python3
"""Self-test of the project-local QEMU and the insn-count plugin, without cargo.

Builds by hand a raw Cortex-M4 image for mps2-an386 whose reset handler reads a
loop count N from a data blob at 0x30000 (loaded with -device loader), runs a
3-instruction loop N times and exits through semihosting SYS_EXIT_EXTENDED
with code 3 (code 4 if the blob is missing, 99 on a fault). It runs QEMU for
two values of N and checks the exit status and that the two instruction counts
differ by exactly (N2 - N1) * 3.

    firmware/tools/selftest.py [N1 N2]
"""
import os
import struct
import subprocess
import sys
import tempfile
import time

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
PER_ITER = 3  # add.w, subs, bne
FIXED = 6     # ldr, ldr, cbz before the loop; movs, adr, bkpt after it
BLOB_ADDR = 0x00030000


def image():
    """Raw image for address 0: vector table, code, literals, exit blocks."""
    # Each item: a label (str) or (size in bytes, encoder(addr, labels) -> bytes).
    h = lambda v: (2, lambda a, l: struct.pack("<H", v))
    pc_rel = lambda op: lambda rt, lab: (2, lambda a, l: struct.pack(
        "<H", op | rt << 8 | (l[lab] - ((a + 4) & ~3)) >> 2))
    ldr_lit, adr = pc_rel(0x4800), pc_rel(0xA000)  # rt = [label]; rt = label
    word = lambda f: (4, lambda a, l: struct.pack("<I", f(l)))

    def cbz(rn, lab):  # forward only, 0..126 bytes
        def enc(a, l):
            off = l[lab] - (a + 4)
            assert 0 <= off <= 126 and off % 2 == 0
            return struct.pack("<H", 0xB100 | (off >> 6) << 9 | ((off >> 1) & 31) << 3 | rn)
        return (2, enc)

    def bne(lab):
        def enc(a, l):
            off = l[lab] - (a + 4)
            assert -256 <= off < 256
            return struct.pack("<H", 0xD100 | ((off >> 1) & 0xFF))
        return (2, enc)

    def semihost_exit(block):  # r0 = SYS_EXIT_EXTENDED, r1 = &[0x20026, code]
        return [h(0x2020), adr(1, block), h(0xBEAB), h(0xE7FE)]  # movs; adr; bkpt 0xab; b .

    prog = [word(lambda l: 0x20010000), word(lambda l: l["reset"] | 1)]
    prog += [word(lambda l: l["fault"] | 1)] * 14
    prog += [
        "reset",
        ldr_lit(2, "lit_blob"), h(0x6812),            # ldr r2, =0x30000; ldr r2, [r2]
        cbz(2, "noblob"),
        "loop",
        (4, lambda a, l: struct.pack("<HH", 0xEB03, 0x0302)),  # add.w r3, r3, r2 (Thumb-2)
        h(0x3A01),                                    # subs r2, #1
        bne("loop"),
        *semihost_exit("blk_ok"),
        "noblob", *semihost_exit("blk_noblob"),
        "fault", *semihost_exit("blk_fault"),
        h(0xBF00),                                    # nop: word-align the literals
        "lit_blob", word(lambda l: BLOB_ADDR),
        "blk_ok", word(lambda l: 0x20026), word(lambda l: 3),
        "blk_noblob", word(lambda l: 0x20026), word(lambda l: 4),
        "blk_fault", word(lambda l: 0x20026), word(lambda l: 99),
    ]
    labels, addr = {}, 0
    for it in prog:
        if isinstance(it, str):
            labels[it] = addr
        else:
            addr += it[0]
    assert labels["lit_blob"] % 4 == 0
    out, addr = b"", 0
    for it in prog:
        if not isinstance(it, str):
            out += it[1](addr, labels)
            addr += it[0]
    return out


def run(qemu, img, blob=None, plugin=None, count_file=None):
    cmd = [qemu, "-machine", "mps2-an386", "-cpu", "cortex-m4", "-nographic",
           "-monitor", "none", "-semihosting-config", "enable=on,target=native",
           "-kernel", img]
    if blob:
        cmd += ["-device", f"loader,file={blob},addr=0x{BLOB_ADDR:08x},force-raw=on"]
    if plugin:
        cmd += ["-plugin", f"{plugin},out={count_file}", "-d", "plugin"]
    t = time.monotonic()
    p = subprocess.run(cmd, stdin=subprocess.DEVNULL, capture_output=True,
                       text=True, timeout=60)
    dt = time.monotonic() - t
    if p.stderr.strip():
        print(p.stderr.strip(), file=sys.stderr)
    count = None
    if plugin:
        try:
            count = int(open(count_file).read())
        except (OSError, ValueError) as e:
            sys.exit(f"selftest: FAIL: no instruction count from the plugin ({e})")
    return p.returncode, count, dt


def main():
    n1, n2 = (int(a) for a in sys.argv[1:3]) if len(sys.argv) == 3 else (1000, 1000000)
    setup = subprocess.run([os.path.join(REPO, "scripts", "qemu-setup")],
                           stdout=subprocess.PIPE, text=True)
    if setup.returncode != 0:
        sys.exit("selftest: scripts/qemu-setup failed")
    bindir = setup.stdout.strip().splitlines()[-1]
    qemu = os.path.join(bindir, "qemu-system-arm")
    plugin = os.path.join(os.path.dirname(bindir), "libinsn.so")
    ok = True
    with tempfile.TemporaryDirectory() as d:
        img = os.path.join(d, "image.bin")
        open(img, "wb").write(image())
        counts = {}
        for n in (n1, n2):
            blob = os.path.join(d, f"n{n}.bin")
            open(blob, "wb").write(struct.pack("<I", n))
            rc, counts[n], dt = run(qemu, img, blob, plugin, os.path.join(d, f"n{n}.txt"))
            print(f"N={n}: exit status {rc}, {counts[n]} instructions, {dt * 1000:.0f} ms")
            if rc != 3:
                print(f"selftest: FAIL: exit status {rc}, expected 3")
                ok = False
            if counts[n] != FIXED + PER_ITER * n:
                print(f"selftest: FAIL: total {counts[n]}, expected {FIXED} + {PER_ITER}*N")
                ok = False
        per = (counts[n2] - counts[n1]) / (n2 - n1)
        print(f"per iteration: {per:g} instructions (expected {PER_ITER})")
        if counts[n2] - counts[n1] != (n2 - n1) * PER_ITER:
            print(f"selftest: FAIL: count difference is not (N2-N1) * {PER_ITER}")
            ok = False
        # Without the blob the image reads 0 at 0x30000 and exits 4: so the
        # runs above did read their N from the -device loader blob.
        rc, _, dt = run(qemu, img)
        print(f"no blob: exit status {rc} (expected 4), boot+exit {dt * 1000:.0f} ms")
        if rc != 4:
            print("selftest: FAIL: image without blob did not exit 4")
            ok = False
    print("selftest: ok" if ok else "selftest: FAILED")
    sys.exit(0 if ok else 1)


if __name__ == "__main__":
    main()
