#!/usr/bin/env bash
# Corrupt piles through the command line: a pile with a NaN position, one with a grain id
# out of range, one that claims a huge array and one cut short must each be refused with
# exit 2 and a message naming the file (never a crash: SIGSEGV would be exit 139).
set -u
hopper="$1"
cd "$(dirname "$0")/../.."
EXPECT_REGEX=1
source tests/harness.sh

scene=data/scenes/default.toml
set_n=(--set fill.grain_count=40)
"$hopper" fill "$scene" "${set_n[@]}" --out "$tmp/fill" --quiet >/dev/null || { echo "FAIL: hopper fill"; exit 1; }
pile="$tmp/fill/pile.bin"

# corrupt OUT WHAT: a copy of the pile with one field of the DEM state changed. The DEM
# state starts at its magic; then the grain count (8 bytes), then length-prefixed arrays
# x, y, vx, ... (doubles), in GrainState::for_each_array order; id is the 14th array.
corrupt() {
  python3 - "$pile" "$1" "$2" <<'PY'
import struct, sys
src, dst, what = sys.argv[1:]
b = bytearray(open(src, "rb").read())
at = b.find(b"HOPPER-DEM-STATE-1") + len("HOPPER-DEM-STATE-1")
n = struct.unpack_from("<Q", b, at)[0]
arrays = at + 8
def array(k):  # offset of the length field of the k-th array (0: x)
    p = arrays
    sizes = [8] * 13 + [4, 4, 1, 1, 1]
    for i in range(k):
        p += 8 + struct.unpack_from("<Q", b, p)[0] * sizes[i]
    return p
if what == "nan":
    struct.pack_into("<d", b, array(0) + 8 + 8 * 3, float("nan"))
elif what == "id":
    struct.pack_into("<I", b, array(13) + 8 + 4 * 2, 4000000000)
elif what == "huge":
    struct.pack_into("<Q", b, array(1), 1 << 61)
elif what == "short":
    b = b[: array(5) + 20]
open(dst, "wb").write(b)
PY
}

for what in nan id huge short; do
  corrupt "$tmp/$what.bin" "$what"
  expect 2 "$tmp/$what.bin" -- "$hopper" run "$scene" "${set_n[@]}" --pile "$tmp/$what.bin" --out "$tmp/run_$what" --quiet
  [ ! -e "$tmp/run_$what/results.json" ] && ok || bad "a refused pile wrote results ($what)"
done
expect 2 "x\[3\] is not finite" -- "$hopper" run "$scene" "${set_n[@]}" --pile "$tmp/nan.bin" --out "$tmp/r" --quiet
expect 2 "grain id 4000000000 at index 2 is out of range" -- "$hopper" run "$scene" "${set_n[@]}" --pile "$tmp/id.bin" --out "$tmp/r" --quiet
expect 2 "truncated" -- "$hopper" run "$scene" "${set_n[@]}" --pile "$tmp/huge.bin" --out "$tmp/r" --quiet
expect 2 "truncated" -- "$hopper" run "$scene" "${set_n[@]}" --pile "$tmp/short.bin" --out "$tmp/r" --quiet
finish
