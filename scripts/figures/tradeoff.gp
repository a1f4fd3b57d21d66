# The trade-off of the modelling study (scripts/study.sh): with St Venant–Kirchhoff, softer AP
# springs bring the no-limit force towards the paper's 1.25 N but make the force-triggered
# re-plans (B, C) vanish; the paper's figures are drawn as dashed lines.
set terminal pngcairo size 900,500 font ",11"
set output outdir.'/ap_stiffness_tradeoff.png'
set title "AP spring stiffness: re-plans against the no-limit force (StVK, calibration seeds)" noenhanced
set logscale x
set xlabel "AP spring stiffness per disc [N/m]"
set ylabel "episodes re-planned [%]"
set y2label "nolimit max tool force, mean [N]"
set logscale y2
set ytics nomirror
set y2tics
set grid
set key top left
set yrange [0:60]
plot data.'/ap_stiffness.dat' using 1:2 with linespoints lw 2 pt 7 lc rgb "#336699" title "lateral re-plans (B), standard", \
     data.'/ap_stiffness.dat' using 1:3 with linespoints lw 2 pt 5 lc rgb "#cc6633" title "re-grasps (C), ignore\\_aps", \
     data.'/ap_stiffness.dat' using 1:4 axes x1y2 with linespoints lw 2 pt 9 lc rgb "#339966" title "nolimit force (right axis)", \
     36 with lines dt 2 lc rgb "#336699" title "paper B = 36", \
     46 with lines dt 2 lc rgb "#cc6633" title "paper C = 46", \
     1.25 axes x1y2 with lines dt 2 lc rgb "#339966" title "paper 1.25 N"
