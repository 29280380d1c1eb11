#!/usr/bin/env bash
# Decode throughput of coplanar's VideoReader versus `ffmpeg -i CLIP -f null -`
# on the same 720p clip in the same run, as a ratio (target >= 0.9), and the
# synthesiser's frames per second.
# Usage: scripts/bench_video.sh [CLIP]   (BUILD_DIR=build by default; the
# build needs -DCOPLANAR_BUILD_BENCHMARKS=ON). Without CLIP a 10 s 720p synth
# clip is generated.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${BUILD_DIR:-$root/build}
bench="$build/tests/benchmarks/bench_video"
synth_bench="$build/tests/benchmarks/bench_synth"
coplanar="$build/apps/coplanar"
for exe in "$bench" "$coplanar"; do
  [ -x "$exe" ] || { echo "bench_video.sh: $exe not built (cmake -DCOPLANAR_BUILD_BENCHMARKS=ON)" >&2; exit 2; }
done
command -v ffmpeg >/dev/null || { echo "bench_video.sh: ffmpeg not found" >&2; exit 2; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
clip=${1:-}
if [ -z "$clip" ]; then
  "$coplanar" synth --out "$tmp/synth" --frames 300 --quiet
  clip="$tmp/synth/clip.mp4"
fi
frames=$("$coplanar" probe --count "$clip" | awk '/^frames:/{print $2}')
size=$("$coplanar" probe "$clip" | awk '/^width:/{w=$2} /^height:/{h=$2} END{print w "x" h}')

# Interleaved rounds (the same load for both): ffmpeg's own decode clock
# (rtime) and VideoReader's real time per decode; best round of each.
best_ffmpeg=0
best_reader=0
for _ in 1 2 3 4 5; do
  rtime=$(ffmpeg -hide_banner -nostdin -nostats -benchmark -i "$clip" -an -f null - 2>&1 |
    sed -n 's/.*rtime=\([0-9.]*\)s.*/\1/p' | tail -1)
  fps=$(awk -v n="$frames" -v t="$rtime" 'BEGIN{printf "%.1f", n / t}')
  best_ffmpeg=$(awk -v a="$best_ffmpeg" -v b="$fps" 'BEGIN{print (b > a) ? b : a}')
  json=$(COPLANAR_BENCH_CLIP="$clip" "$bench" --benchmark_filter='BM_VideoReaderDecode/threads:0/prefetch:4/' \
    --benchmark_min_time=0.3 --benchmark_format=json 2>/dev/null)
  fps=$(printf '%s\n' "$json" | grep '"items_per_second"' | sed 's/.*: *\([0-9.e+]*\).*/\1/' | head -1)
  best_reader=$(awk -v a="$best_reader" -v b="$fps" 'BEGIN{printf "%.1f", (b > a) ? b : a}')
done
reader_fps=$best_reader
ratio=$(awk -v a="$reader_fps" -v b="$best_ffmpeg" 'BEGIN{printf "%.2f", a / b}')

echo "clip: $clip ($size, $frames frames)"
echo "ffmpeg -f null decode: $best_ffmpeg fps (best of 5 rounds)"
echo "VideoReader decode to BGR: $reader_fps fps (best of 5 rounds, interleaved; opening not timed, as ffmpeg's rtime)"
echo "decode ratio VideoReader/ffmpeg: $ratio (target >= 0.9)"
if [ -x "$synth_bench" ]; then
  sjson=$("$synth_bench" --benchmark_filter='BM_SynthRenderFrame/720/|BM_SynthClip720p' \
    --benchmark_format=json 2>/dev/null)
  printf '%s\n' "$sjson" | awk '/"name"/{gsub(/[",]/,"",$2); name=$2}
    /"items_per_second"/{gsub(/,/,"",$2); printf "synth %s: %.1f frames/s\n", name, $2}'
fi
