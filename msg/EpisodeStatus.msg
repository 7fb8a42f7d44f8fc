# State of the current episode, published by the simulator after every decision step and reset.
std_msgs/Header header          # stamp: sim time of the step; frame_id: odom

uint8 RUNNING=0
uint8 SUCCESS=1                 # within goal_radius_m of the goal
uint8 COLLISION=2               # ODE contact with the UAV body, or closer than d_coll (episode.collision_rule)
uint8 OUT_OF_BOUNDS=3           # left the arena
uint8 TIMEOUT=4                 # T_max decisions without another outcome
uint8 outcome

string scenario                 # scenario name (file stem, e.g. mission_1)
uint64 seed                     # seed of the episode generator
uint64 episode_index            # index of the episode within (scenario, seed)
uint32 step                     # decisions taken so far in this episode
float64 reward                  # reward of the last decision step
float64 episode_return          # undiscounted sum of rewards so far
RewardTerms terms               # last step's reward, term by term
RewardTerms terms_sum           # each term summed over the episode
float64 distance_to_goal_m      # metres, in the horizontal plane
float64 min_obstacle_range_m    # metres, minimum LiDAR range at this step (d_o)
float64 path_length_m           # metres flown so far in this episode
geometry_msgs/Point start       # metres, odom frame
geometry_msgs/Point goal        # metres, odom frame
float64[4] arena                # metres, odom frame: x_min, x_max, y_min, y_max (leaving it: OUT_OF_BOUNDS;
                                # the goal guide's geofence); all 0: unknown
