# Initial planning time against the grid size N, fras vs the paper's encoding vs Table I.
set terminal pngcairo size 900,550 font ",11"
set output outdir.'/planning_time.png'
set title "Initial planning time (mean over f = 10, 30, 50, 70%)"
set xlabel "grid N (N × N candidate grasp blocks)"
set ylabel "planning time [ms]"
set logscale y
set grid
set key top left
set xrange [4.5:10.5]
$paper << EOD
5 240
6 645
7 1452.5
8 2952.5
9 5650
10 10187.5
EOD
plot data.'/plan_fras.dat' using 1:2 smooth unique with linespoints pt 7 lc rgb "#336699" title "fras encoding (this machine)", \
     data.'/plan_paper.dat' using 1:2 smooth unique with linespoints pt 5 lc rgb "#cc6633" title "paper encoding, clingo 5.4 (this machine)", \
     $paper using 1:2 with linespoints pt 9 lc rgb "gray30" title "paper, Table I (2.6 GHz i7)"
