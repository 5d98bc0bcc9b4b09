# A block of uniformly sampled data from one sensor (one or more channels).

# stamp: time of the block's FIRST sample; sample k of every channel was taken
# at stamp + k / sample_rate_hz. frame_id: the sensor's frame (e.g. "lp_front_probe").
std_msgs/Header header

# Sampling rate of every channel in the block [Hz].
float64 sample_rate_hz

# Name of each channel, in the order the channels appear in data
# (e.g. ["x", "y"] for a displacement probe pair).
string[] channel_names

# Physical unit shared by all channels (e.g. "m", "m/s^2", "N").
string unit

# Number of samples in each channel; len(data) == len(channel_names) * samples_per_channel.
uint32 samples_per_channel

# Sample values, channel-major: all samples of channel 0, then all of channel 1, ...
# Sample k of channel c is data[c * samples_per_channel + k].
float64[] data
