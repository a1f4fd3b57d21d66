# Tool force against lift height, one panel per scenario, with the force limit ε.
set terminal pngcairo size 1500,450 font ",11"
set output outdir.'/force_vs_lift_'.profile.'.png'
set multiplot layout 1,3 title "Tool force during pulls, configs/".profile.".yaml (each line one episode)" noenhanced
eps = 0.5
set xlabel "lift above grasp height [mm]"
set ylabel "tool force [N]"
set grid
set key top left
do for [s in "standard ignore_aps nolimit"] {
  set title s noenhanced
  f = data.'/force_'.s.'.dat'
  plot f using 1:2 with lines lc rgb "#80336699" lw 1 title "episodes", \
       eps with lines lc rgb "red" lw 2 dt 2 title "ε = 0.5 N"
}
unset multiplot
