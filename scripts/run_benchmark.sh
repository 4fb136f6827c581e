#!/usr/bin/env bash
# The benchmark table: every built-in task x data regime (medium, replay, medium_expert) x
# LfD(1)/LfD(5), every algorithm (ADR in each weight mode, ADR without ADE, BC-demo, BC-all,
# BC-top) for several training seeds, evaluated in closed loop in-process (adr_benchmark: the
# same environment code as sim_node). Writes OUT/results.csv, OUT/results.md and one PNG bar
# chart per task (OUT/<task>.png). Arguments are passed to adr_benchmark, e.g.
#   scripts/run_benchmark.sh --seeds 3 --preset default --output output/benchmark
# The ROS loop's agreement with the in-process score is checked by scripts/run_pipeline.sh.
set -eo pipefail
repo="$(cd "$(dirname "$0")/.." && pwd)"
source "$repo/scripts/setup.sh"
set -u
out="$repo/output/benchmark"
args=("$@")
for ((i = 0; i < ${#args[@]}; ++i)); do
  [[ "${args[$i]}" == "--output" ]] && out="${args[$((i + 1))]}"
done
"$ADR_WS/devel/lib/adr_imitation/adr_benchmark" --output "$out" "$@"

# one chart per task: clusters = (regime, demos), bars = algorithms
for task in $(awk -F, 'NR > 1 { print $1 }' "$out/results.csv" | sort -u); do
  awk -F, -v task="$task" 'NR > 1 && $1 == task {
      key = $2 " LfD(" $3 ")"; cell = key SUBSEP $4
      n[cell]++; s[cell] += $7; ss[cell] += $7 * $7
      if (!(key in kseen)) { kseen[key] = 1; keys[++nk] = key }
      if (!($4 in aseen)) { aseen[$4] = 1; algs[++na] = $4 }
    }
    END {
      printf "group"; for (j = 1; j <= na; j++) printf "\t%s\t%s-std", algs[j], algs[j]; printf "\n"
      for (i = 1; i <= nk; i++) {
        printf "\"%s\"", keys[i]
        for (j = 1; j <= na; j++) {
          c = keys[i] SUBSEP algs[j]; m = s[c] / n[c]; v = ss[c] / n[c] - m * m; if (v < 0) v = 0
          printf "\t%.2f\t%.2f", m, sqrt(v)
        }
        printf "\n"
      }
    }' "$out/results.csv" > "$out/$task.dat"
  columns=$(head -n 1 "$out/$task.dat" | awk -F'\t' '{ print (NF - 1) / 2 }')
  gnuplot <<GNUPLOT
set terminal pngcairo size 1200,550 noenhanced
set output "$out/$task.png"
set title "$task: normalised score of the final policy, mean +- std over training seeds"
set style data histogram
set style histogram errorbars gap 2 lw 1
set style fill solid 0.7 border -1
set datafile separator "\t"
set key outside right top
set grid ytics
set yrange [*:120]
set ylabel "normalised score"
plot for [k=1:$columns] "$out/$task.dat" using 2*k:2*k+1:xtic(1) title columnhead(2*k)
GNUPLOT
done
echo "wrote $out/results.csv, $out/results.md and $(ls "$out"/*.png | wc -l) charts"
