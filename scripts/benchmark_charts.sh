#!/usr/bin/env bash
# The charts of a benchmark sweep's output directory, from its results.csv and metrics.csv
# (written by adr_benchmark, locally or by the merge job of a Slurm sweep):
#   OUT/<task>.png                  bars: mean +- std over seeds of every algorithm, per
#                                   (regime, demos); cells without a score are left out, and
#                                   so is an algorithm without a score on the task (gnuplot
#                                   draws nothing when a histogram column has no point)
#   OUT/<task>_learning_curves.png  the policy regression loss of training seed 0
#   scripts/benchmark_charts.sh OUT
set -euo pipefail
out="${1:?usage: benchmark_charts.sh OUTPUT_DIR}"
[[ -f "$out/results.csv" && -f "$out/metrics.csv" ]] ||
  { echo "benchmark_charts: no results.csv and metrics.csv in $out" >&2; exit 1; }
command -v gnuplot > /dev/null ||
  { echo "benchmark_charts: gnuplot is not installed (Debian package gnuplot-nox)" >&2; exit 1; }

# one chart per task: clusters = (regime, demos), bars = algorithms
for task in $(awk -F, 'NR > 1 { print $1 }' "$out/results.csv" | sort -u); do
  awk -F, -v task="$task" 'NR > 1 && $1 == task {
      key = $2 " LfD(" $3 ")"; cell = key SUBSEP $4
      if ($10 == "ok") { n[cell]++; s[cell] += $7; ss[cell] += $7 * $7 }
      if (!(key in kseen)) { kseen[key] = 1; keys[++nk] = key }
      if ($10 == "ok" && !($4 in aseen)) { aseen[$4] = 1; algs[++na] = $4 }
    }
    END {
      printf "group"; for (j = 1; j <= na; j++) printf "\t%s\t%s-std", algs[j], algs[j]; printf "\n"
      for (i = 1; i <= nk; i++) {
        printf "\"%s\"", keys[i]
        for (j = 1; j <= na; j++) {
          c = keys[i] SUBSEP algs[j]
          if (n[c] == 0) { printf "\tNaN\tNaN"; continue }
          m = s[c] / n[c]; v = ss[c] / n[c] - m * m; if (v < 0) v = 0
          printf "\t%.2f\t%.2f", m, sqrt(v)
        }
        printf "\n"
      }
    }' "$out/results.csv" > "$out/$task.dat"
  columns=$(head -n 1 "$out/$task.dat" | awk -F'\t' '{ print (NF - 1) / 2 }')
  groups=$(($(wc -l < "$out/$task.dat") - 1))
  # wide enough for every group's bars; group labels slanted so that long regimes do not overlap
  width=$((groups * (columns * 14 + 40) + 420))
  ((width < 1200)) && width=1200
  gnuplot <<GNUPLOT
set terminal pngcairo size $width,650 noenhanced
set xtics rotate by -30 left
set bmargin 9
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
# learning curves from metrics.csv: per task one panel per (regime, demos), one curve per
# algorithm (the policy regression loss of training seed 0)
rm -rf "$out/curves" && mkdir -p "$out/curves"
awk -F, 'NR > 1 && $5 == 0 && $6 == "policy" && $8 == "loss" {
    print $7, $9 > (dir "/" $1 "__" $2 "__" $3 "__" $4 ".dat")
  }' dir="$out/curves" "$out/metrics.csv"
for task in $(awk -F, 'NR > 1 { print $1 }' "$out/results.csv" | sort -u); do
  cells=$(awk -F, -v task="$task" 'NR > 1 && $1 == task && !seen[$2 "__" $3]++ { print $2 "__" $3 }' \
    "$out/results.csv")
  count=$(echo "$cells" | wc -w)
  ((count > 0)) || continue
  columns=$((count < 3 ? count : 3))
  rows=$(((count + columns - 1) / columns))
  {
    echo "set terminal pngcairo size $((460 * columns)),$((340 * rows)) noenhanced"
    echo "set output \"$out/${task}_learning_curves.png\""
    echo "set multiplot layout $rows,$columns title \"$task: policy regression loss over training (seed 0)\""
    echo "set logscale y; set grid; set key top right font \",8\"; set xlabel \"policy step\""
    echo "set xtics rotate by -45 left font \",9\""
    for cell in $cells; do
      echo "set title \"${cell%%__*} LfD(${cell##*__})\""
      plots=()
      for file in "$out/curves/${task}__${cell}__"*.dat; do
        [[ -f "$file" ]] || continue
        algorithm="${file##*__}"
        plots+=("\"$file\" using 1:2 with lines title \"${algorithm%.dat}\"")
      done
      ((${#plots[@]})) && echo "plot $(IFS=,; echo "${plots[*]}")"
    done
    echo "unset multiplot"
  } | gnuplot
done
echo "wrote $(ls "$out"/*.png | wc -l) charts into $out"
