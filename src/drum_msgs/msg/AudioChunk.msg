# Synthesised mono audio. Consecutive chunks continue exactly:
# next.first_sample == first_sample + len(samples).
Header header           # stamp = time of the first sample
uint32 sample_rate      # Hz
uint64 first_sample     # index of the first sample since sim time 0
float32[] samples       # mono, -1..1
