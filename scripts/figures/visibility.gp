# Histogram of the final ROI visibility per scenario, with δ.
set terminal pngcairo size 900,500 font ",11"
set output outdir.'/visibility_histogram_'.profile.'.png'
set title "Final ROI visibility per scenario, configs/".profile.".yaml (same seeds)" noenhanced
set xlabel "visibility [%]"
set ylabel "episodes"
set grid ytics
set style fill transparent solid 0.5 noborder
binwidth = 5
bin(x) = binwidth * floor(x / binwidth) + binwidth / 2.0
set boxwidth binwidth * 0.9
set xrange [0:105]
set arrow from 70, graph 0 to 70, graph 1 nohead lc rgb "red" dt 2 lw 2
set label "δ = 70%" at 71, graph 0.95 tc rgb "red"
plot data.'/visibility_standard.dat' using (bin($1)):(1.0) smooth frequency with boxes lc rgb "#336699" title "standard", \
     data.'/visibility_ignore_aps.dat' using (bin($1)):(1.0) smooth frequency with boxes lc rgb "#cc6633" title "ignore\\_aps", \
     data.'/visibility_nolimit.dat' using (bin($1)):(1.0) smooth frequency with boxes lc rgb "#339966" title "nolimit"
