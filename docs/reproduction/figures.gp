# Drawn by `endoswarm reproduce`: one boxplot per figure (Tukey whiskers, 1.5 IQR).
set terminal svg size 640,420 dynamic noenhanced font 'sans,12' background rgb 'white'
set style data boxplot
set style boxplot outliers pointtype 7
set pointsize 0.5
set style fill solid 0.25 border -1
set boxwidth 0.5
set grid ytics
set key off

set output "world1-fig4a.svg"
set title "Fig. 4(a), world1, neural-endocrine: total collected after 300 s"
set xlabel "robots"
set ylabel "pieces of rubbish collected"
set xtics norotate
set xrange [0.5:7.5]
set yrange [0:11.88]
plot "world1-fig4a.dat" using (1):2:(0.5):1 with boxplot

set output "world1-fig4b.svg"
set title "Fig. 4(b), world1, neural-endocrine: total collected after 1200 s"
set xlabel "robots"
set ylabel "pieces of rubbish collected"
set xtics norotate
set xrange [0.5:7.5]
set yrange [0:21.6]
plot "world1-fig4b.dat" using (1):2:(0.5):1 with boxplot

set output "world1-fig5a.svg"
set title "Fig. 5(a), world1, neural-endocrine: collected per robot after 300 s"
set xlabel "robots"
set ylabel "pieces of rubbish per robot"
set xtics norotate
set xrange [0.5:7.5]
set yrange [0:6.48]
plot "world1-fig5a.dat" using (1):2:(0.5):1 with boxplot

set output "world1-fig5b.svg"
set title "Fig. 5(b), world1, neural-endocrine: collected per robot after 1200 s"
set xlabel "robots"
set ylabel "pieces of rubbish per robot"
set xtics norotate
set xrange [0.5:7.5]
set yrange [0:15.12]
plot "world1-fig5b.dat" using (1):2:(0.5):1 with boxplot

set output "world1-fsm-fig4a.svg"
set title "Fig. 4(a), world1, FSM baseline: total collected after 300 s"
set xlabel "robots"
set ylabel "pieces of rubbish collected"
set xtics norotate
set xrange [0.5:7.5]
set yrange [0:11.88]
plot "world1-fsm-fig4a.dat" using (1):2:(0.5):1 with boxplot

set output "world1-fsm-fig4b.svg"
set title "Fig. 4(b), world1, FSM baseline: total collected after 1200 s"
set xlabel "robots"
set ylabel "pieces of rubbish collected"
set xtics norotate
set xrange [0.5:7.5]
set yrange [0:21.6]
plot "world1-fsm-fig4b.dat" using (1):2:(0.5):1 with boxplot

set output "world1-fsm-fig5a.svg"
set title "Fig. 5(a), world1, FSM baseline: collected per robot after 300 s"
set xlabel "robots"
set ylabel "pieces of rubbish per robot"
set xtics norotate
set xrange [0.5:7.5]
set yrange [0:5.4]
plot "world1-fsm-fig5a.dat" using (1):2:(0.5):1 with boxplot

set output "world1-fsm-fig5b.svg"
set title "Fig. 5(b), world1, FSM baseline: collected per robot after 1200 s"
set xlabel "robots"
set ylabel "pieces of rubbish per robot"
set xtics norotate
set xrange [0.5:7.5]
set yrange [0:11.88]
plot "world1-fsm-fig5b.dat" using (1):2:(0.5):1 with boxplot

set output "world2-fig4a.svg"
set title "Fig. 4(a), world2, neural-endocrine: total collected after 300 s"
set xlabel "robots"
set ylabel "pieces of rubbish collected"
set xtics norotate
set xrange [0.5:7.5]
set yrange [0:11.88]
plot "world2-fig4a.dat" using (1):2:(0.5):1 with boxplot

set output "world2-fig4b.svg"
set title "Fig. 4(b), world2, neural-endocrine: total collected after 1200 s"
set xlabel "robots"
set ylabel "pieces of rubbish collected"
set xtics norotate
set xrange [0.5:7.5]
set yrange [0:19.44]
plot "world2-fig4b.dat" using (1):2:(0.5):1 with boxplot

set output "world2-fig5a.svg"
set title "Fig. 5(a), world2, neural-endocrine: collected per robot after 300 s"
set xlabel "robots"
set ylabel "pieces of rubbish per robot"
set xtics norotate
set xrange [0.5:7.5]
set yrange [0:4.32]
plot "world2-fig5a.dat" using (1):2:(0.5):1 with boxplot

set output "world2-fig5b.svg"
set title "Fig. 5(b), world2, neural-endocrine: collected per robot after 1200 s"
set xlabel "robots"
set ylabel "pieces of rubbish per robot"
set xtics norotate
set xrange [0.5:7.5]
set yrange [0:9.72]
plot "world2-fig5b.dat" using (1):2:(0.5):1 with boxplot

set output "world1-ablation.svg"
set title "Ablation: total collected after 1200 s, 5 robots"
set xlabel "behaviour disabled"
set ylabel "pieces of rubbish collected"
set xtics rotate by -35
set xrange [0.5:13.5]
set yrange [0:21.6]
plot "world1-ablation.dat" using (1):2:(0.5):1 with boxplot
