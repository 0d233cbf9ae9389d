#!/usr/bin/env bash
# Campaign throughput and memory: cases/s with 1 and 2 threads, and peak RSS for campaigns of
# 1e4, 1e5 and 1e6 cases (a dispersed Latin-hypercube design over the three vehicles, with the
# density profile on, so every column of the cases table is written).
#
#   scripts/bench-throughput.sh [SIZES...]     default sizes: 10000 100000 1000000
#   REPEATS=N (default 3): runs per size and thread count; the row gives the median wall time
#   and the largest peak RSS (on a shared or virtual machine single runs scatter by ±10 %).
#
# Prints one Markdown table row per size and thread count. With the defaults it takes about
# three minutes on two cores (the 1e6 runs are two thirds of it).
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release --locked -q
bin=target/release/reentry
work="${TMPDIR:-/tmp}/reentry-throughput"
rm -rf "$work"; mkdir -p "$work"
sizes=("$@"); [ ${#sizes[@]} -gt 0 ] || sizes=(10000 100000 1000000)

echo "| cases | threads | wall s | cases/s | peak RSS MiB |"
echo "|---|---|---|---|---|"
for n in "${sizes[@]}"; do
    per_vehicle=$(( (n + 2) / 3 ))
    spec="$work/spec-$n.toml"
    cat > "$spec" <<SPEC
name = "throughput-$n"
seed = 1
vehicles = ["sphere-cone-45", "sphere-cone-60", "truncated-sphere"]
[design]
kind = "latin-hypercube"
samples = $per_vehicle
[factors]
alpha_deg = { distribution = "uniform", min = -8.0, max = 0.0 }
gamma_deg = { distribution = "uniform", min = -7.2, max = -5.8 }
[dispersions]
density_scale_pct = { distribution = "normal", sd = 5.0 }
density_profile = true
mass_pct = { distribution = "normal", sd = 1.0 }
cd_pct = { distribution = "normal", sd = 3.0 }
gamma_deg = { distribution = "normal", sd = 0.05 }
[output]
batch_size = 4096
SPEC
    for threads in 1 2; do
        [ "$n" -ge 1000000 ] && [ "$threads" = 1 ] && continue   # 1e6 on one thread: skip, twice as long
        out="$work/out-$n-$threads"
        walls=(); rss_max=0
        for _ in $(seq "${REPEATS:-3}"); do
            /usr/bin/time -f "%M %e" -o "$work/time" "$bin" run "$spec" --output "$out" --threads "$threads" --quiet --fresh > "$work/summary"
            read -r rss_kb wall < "$work/time"
            walls+=("$wall")
            [ "$rss_kb" -gt "$rss_max" ] && rss_max=$rss_kb
            rm -rf "$out"
        done
        wall=$(printf '%s\n' "${walls[@]}" | sort -g | awk '{ a[NR] = $1 } END { print (NR % 2) ? a[(NR + 1) / 2] : (a[NR / 2] + a[NR / 2 + 1]) / 2 }')
        cases=$(( per_vehicle * 3 ))
        rate=$(awk -v c="$cases" -v w="$wall" 'BEGIN { printf "%.0f", c / w }')
        echo "| $cases | $threads | $wall | $rate | $(( rss_max / 1024 )) |"
    done
done
