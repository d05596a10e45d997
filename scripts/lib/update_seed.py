"""Seeds for the update fuzz targets. With --can, for update_can.rs: the
8-byte frames of a whole CAN upload of the plan file (INITIATE, blocks of
32 segments, END with the CRC-32, STATUS; docs/can-protocol.md). Else, for
update.rs: a
mode byte (0: a controller without keys), then the postcard bytes of each
Frame<Down> of a whole upload of the plan file given, status, a run and a
shutdown, separated by 0xFF. Postcard: varints for integers, the variant's
index for an enum (protocol.rs's Down: Run 0, Acted 1, Reading 2, Shutdown
3, Begin 4, Chunk 5, Commit 6, Status 7)."""
import sys


def varint(n):
    out = bytearray()
    while True:
        b = n & 0x7F
        n >>= 7
        if n:
            out.append(b | 0x80)
        else:
            out.append(b)
            return bytes(out)


def frame(seq, variant, *fields):
    return varint(seq) + varint(variant) + b"".join(fields)


def can_frames(plan):
    import zlib
    token = 7
    n = len(plan)
    frames = [bytes([0xC6, 0x50, 0x1F, 0x01, n & 0xFF, (n >> 8) & 0xFF, n >> 16, token])]
    for block in range(0, n, 32 * 7):
        for seq, at in enumerate(range(block, min(block + 32 * 7, n), 7), start=1):
            frames.append(bytes([seq]) + plan[at:at + 7].ljust(7, b"\0"))
    frames.append(bytes([0xC1]) + zlib.crc32(plan).to_bytes(4, "little") + bytes([token, 0, 0]))
    frames.append(bytes([0x90, 0x50, 0x1F, 0x01, 0, 0, 0, 0]))
    return b"".join(frames)


if sys.argv[1] == "--can":
    sys.stdout.buffer.write(can_frames(open(sys.argv[2], "rb").read()))
    sys.exit(0)

plan = open(sys.argv[1], "rb").read()
upload = 7
frames = [frame(1, 4, varint(upload), varint(len(plan)))]
for k, at in enumerate(range(0, len(plan), 120)):
    data = plan[at:at + 120]
    frames.append(frame(2 + k, 5, varint(upload), varint(at), varint(len(data)), data))
n = len(frames) + 1
frames += [frame(n, 6, varint(upload)), frame(n + 1, 7), frame(n + 2, 0, varint(0)), frame(n + 3, 3)]
# 0xFF separates pieces, so no piece may hold one.
assert all(0xFF not in f for f in frames), "a frame holds 0xFF"
sys.stdout.buffer.write(b"\x00" + b"\xff".join(frames))
