# Sourced by scripts/test and .ci/run: `phase_done NAME` prints how long the
# phase since the previous call (or since sourcing) took, and the total since
# phase_timer_start (seconds since the epoch; .ci/run exports it for scripts/test).
phase_timer_start=${phase_timer_start:-$EPOCHSECONDS}
phase_timer_last=$EPOCHSECONDS
phase_done() {
  printf 'phase: %-28s %5d s   (total %5d s)\n' "$1" $((EPOCHSECONDS - phase_timer_last)) \
    $((EPOCHSECONDS - phase_timer_start))
  phase_timer_last=$EPOCHSECONDS
}
