# Timing and health of one planner decision (policy, APF or DWA).
std_msgs/Header header          # stamp of the decision (the newest input's stamp)
string planner                  # "sacp", "apf", "dwa", ...
uint64 decision_index           # decisions made since start-up
float32 preprocess_ms           # milliseconds: building the planner input from the messages
float32 inference_ms            # milliseconds: model forward pass or planner search
float32 total_ms                # milliseconds: callback entry to command published
float32 max_input_age_ms        # milliseconds: age of the oldest input used, at decision time
bool stale                      # true if an input was older than the staleness timeout (zero command sent)
geometry_msgs/Twist command     # the command published (m/s, rad/s)
