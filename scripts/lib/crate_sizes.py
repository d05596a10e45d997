#!/usr/bin/env python3
"""Flash bytes per crate of an ELF: reads `llvm-nm -C --print-size` lines
on stdin, prints "crate.NAME BYTES" lines. A symbol belongs to the crate of
its first path segment; a trait impl (`<T as Trait>::f`) to T's crate, or
the trait's for a primitive T; symbols without a path (start-up, memcpy)
to "other". Code inlined into another crate's function counts there."""
import re
import sys
from collections import Counter

sizes = Counter()
for line in sys.stdin:
    parts = line.split(None, 3)
    if len(parts) < 4 or parts[2] not in "tTrRdD":
        continue
    size, name = int(parts[1]), parts[3].strip()
    if name.startswith("<"):
        inner = name[1:]
        ty, _, trait = inner.partition(" as ")
        ty = re.sub(r"^(&mut |&|\*const |\*mut |dyn )+", "", ty)
        name = ty if "::" in ty else trait
    crate = name.split("::", 1)[0] if "::" in name else "other"
    crate = re.sub(r"[^A-Za-z0-9_].*", "", crate) or "other"
    sizes[crate] += size
for crate, size in sorted(sizes.items()):
    print(f"crate.{crate} {size}")
