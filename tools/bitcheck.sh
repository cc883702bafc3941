#!/usr/bin/env bash
# Byte-identity check for speed work: renders every fixture scene (fixtures/scenes/*.toml) with
# two `shadelab` binaries and compares the SHA-256 of every output file.
#
#   tools/bitcheck.sh REF_BIN NEW_BIN [WORKDIR]
#
# Per scene and per thread count (1 and 2): PNG alone (linear and --srgb, the 8-bit path with no
# other output asked), PNG + EXR + --aux together, each under the scene's own shading and under
# --shading flat|gouraud|phong × --interpolation perspective|affine (the 1080p perf scenes: their
# own options and --shading gouraud|flat only, to keep the run short), and the counters of
# --stats-json without the timings. SHADELAB_SIMD is passed through (set it to compare kernel
# paths: e.g. REF on avx2, NEW on baseline via BITCHECK_NEW_SIMD=baseline).
# Exits 1 and lists the differing files if any output differs.
set -euo pipefail
ref=$(realpath "$1")
new=$(realpath "$2")
work=${3:-$(mktemp -d)}
root=$(cd "$(dirname "$0")/.." && pwd)
mkdir -p "$work"

render_all() { # BIN OUTDIR [SIMD]
    local bin=$1 out=$2 env=()
    [[ -z ${3:-} ]] || env=("SHADELAB_SIMD=$3")
    rm -rf "$out" && mkdir -p "$out"
    for scene in "$root"/fixtures/scenes/*.toml; do
        local name variants
        name=$(basename "$scene" .toml)
        if [[ $name == perf-* ]]; then
            variants=("own" "--shading gouraud" "--shading flat")
        else
            variants=("own")
            for s in flat gouraud phong; do
                for i in perspective affine; do
                    variants+=("--shading $s --interpolation $i")
                done
            done
        fi
        for t in 1 2; do
            for v in "${variants[@]}"; do
                local flags=() tag
                [[ $v == own ]] || read -r -a flags <<<"$v"
                tag="$name.t$t.$(echo "$v" | tr -d ' -')"
                local d="$out/$tag"
                mkdir -p "$d/aux"
                env -u SHADELAB_SIMD "${env[@]}" "$bin" render "$scene" "${flags[@]}" --threads "$t" \
                    -o "$d/only.png" 2>/dev/null
                env -u SHADELAB_SIMD "${env[@]}" "$bin" render "$scene" "${flags[@]}" --threads "$t" \
                    -o "$d/only-srgb.png" --srgb 2>/dev/null
                env -u SHADELAB_SIMD "${env[@]}" "$bin" render "$scene" "${flags[@]}" --threads "$t" \
                    -o "$d/all.png" --exr "$d/all.exr" --aux "$d/aux" \
                    --stats-json "$d/stats.json" 2>/dev/null
                grep -v '"frame_ms_\|"mpix_per_s\|"covered_mpix_per_s\|"scene"' "$d/stats.json" >"$d/counts.txt"
                rm "$d/stats.json"
            done
        done
    done
    (cd "$out" && find . -type f | sort | xargs sha256sum) >"$out.sha256"
}

# The reference outputs are kept in WORKDIR and reused while REF_BIN and the scenes are unchanged.
key=$(cat "$ref" "$root"/fixtures/scenes/* | sha256sum | cut -c1-16)-${BITCHECK_REF_SIMD:-${SHADELAB_SIMD:-}}
if [[ ! -f $work/ref.sha256 || $(cat "$work/ref.key" 2>/dev/null) != "$key" ]]; then
    render_all "$ref" "$work/ref" "${BITCHECK_REF_SIMD:-${SHADELAB_SIMD:-}}"
    echo "$key" >"$work/ref.key"
fi
render_all "$new" "$work/new" "${BITCHECK_NEW_SIMD:-${SHADELAB_SIMD:-}}"
files=$(wc -l <"$work/ref.sha256")
if diff "$work/ref.sha256" "$work/new.sha256" >"$work/diff.txt"; then
    echo "bitcheck: $files files identical ($(ls "$root"/fixtures/scenes/*.toml | wc -l) scenes, threads 1 and 2)"
else
    echo "bitcheck: outputs differ:" >&2
    cat "$work/diff.txt" >&2
    exit 1
fi
