# Every hit with window_start <= stamp < window_end. Windows tile sim time with no gap or overlap and are
# published even when empty, so a subscriber knows when it has seen every contact up to a time.
Header header
time window_start
time window_end
DrumHit[] hits
