# One beat the planner was asked to play.
time stamp          # when the stick must meet the drum (sim time)
string drum         # kit code: SD HH CC RC T1 T2
string stick        # left | right
float32 velocity    # loudness 0..1 (ghost < normal < accent)
