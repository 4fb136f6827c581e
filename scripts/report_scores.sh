#!/usr/bin/env bash
# Turns the evaluation CSVs of a pipeline run (OUT/eval/<algorithm>_seed<k>.csv) into the score
# table (OUT/scores.md, OUT/scores.csv: mean +- std over training seeds of each seed's mean
# normalised score) and PNG plots (OUT/scores.png: bars with error bars; OUT/learning_curves.png:
# the policy loss of seed 0 of each algorithm, from OUT/models/*.policy.csv).
#   scripts/report_scores.sh OUT TASK DEMOS SUBOPTIMAL BEHAVIOUR EPISODES
set -euo pipefail
out="$1" task="$2" demos="$3" suboptimal="$4" behaviour="$5" episodes="$6"

# per (algorithm, seed) mean score, then per algorithm mean +- population std over seeds
for csv in "$out"/eval/*_seed*.csv; do
  name="$(basename "$csv" .csv)"
  awk -F, -v algorithm="${name%_seed*}" 'NR > 1 { s += $6; r += $5; n++ }
    END { printf "%s,%.6f,%.6f\n", algorithm, s / n, r / n }' "$csv"
done | sort | awk -F, '
  { n[$1]++; s[$1] += $2; ss[$1] += $2 * $2; r[$1] += $3; if (!($1 in order)) { order[$1] = ++k; names[k] = $1 } }
  END {
    print "algorithm,seeds,mean_score,std_score,mean_return"
    for (i = 1; i <= k; i++) {
      a = names[i]; m = s[a] / n[a]; v = ss[a] / n[a] - m * m; if (v < 0) v = 0
      printf "%s,%d,%.2f,%.2f,%.3f\n", a, n[a], m, sqrt(v), r[a] / n[a]
    }
  }' > "$out/scores.csv"

{
  echo "Task **$task**: LfD($demos) noisy-expert demonstrations + $suboptimal $behaviour episodes;"
  echo "normalised score of the final policy (100 = scripted expert, 0 = uniform random), mean ± std"
  echo "over training seeds, each seed evaluated on $episodes closed-loop episodes through ROS."
  echo
  echo "| algorithm | seeds | normalised score | mean return |"
  echo "|---|---|---|---|"
  awk -F, 'NR > 1 { printf "| %s | %s | %.1f ± %.1f | %.2f |\n", $1, $2, $3, $4, $5 }' "$out/scores.csv"
} > "$out/scores.md"
echo
cat "$out/scores.md"

# plots (gnuplot from Debian's gnuplot-nox)
awk -F, 'NR > 1 { gsub(/_/, "-", $1); print NR - 2, $1, $3, $4 }' "$out/scores.csv" > "$out/scores.dat"
bars=$(wc -l < "$out/scores.dat")
gnuplot <<GNUPLOT
set terminal pngcairo size 900,500 noenhanced
set output "$out/scores.png"
set title "$task: normalised score, mean +- std over training seeds"
set style fill solid 0.6 border -1
set boxwidth 0.6
set xrange [-0.6:$bars - 0.4]
set yrange [*:110]
set grid ytics
set xtics rotate by -30
set ylabel "normalised score"
plot "$out/scores.dat" using 1:3:4:xtic(2) with boxerrorbars lc rgb "#3b75af" notitle
GNUPLOT
curves=()
for csv in "$out"/models/*_seed0.adr.policy.csv; do
  [[ -f "$csv" ]] || continue
  name="$(basename "$csv" _seed0.adr.policy.csv)"
  curves+=("\"$csv\" using 1:2 with lines title \"${name//_/-}\"")
done
if ((${#curves[@]})); then
  plot_list="$(IFS=,; echo "${curves[*]}")"
  gnuplot <<GNUPLOT
set terminal pngcairo size 900,500 noenhanced
set output "$out/learning_curves.png"
set title "$task: policy loss (seed 0)"
set datafile separator ","
set key autotitle columnhead
set logscale y
set grid
set xlabel "policy step"
set ylabel "loss"
plot $plot_list
GNUPLOT
fi
echo
echo "wrote $out/scores.md, $out/scores.csv, $out/scores.png, $out/learning_curves.png"
