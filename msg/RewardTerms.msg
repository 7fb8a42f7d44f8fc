# The paper's nine reward terms for one decision step (eqs. 4-12), each already multiplied by its
# coefficient, so that their sum is the step reward. Dimensionless.
float64 distance        # c_d * (d_prev - d): progress toward the goal
float64 forward         # +c_p * v/v_max if v >= 0, else -c_p * |v/v_max|
float64 heading         # c_diff * cos(theta_diff)
float64 smoothness      # -c_s * delta_a (normalised action change)
float64 completion      # +200 * c_m on success, else 0
float64 collision       # -c_c * 50 / d_o inside the pre-collision band, -100 * c_c on collision
float64 out_of_bounds   # -100 * c_o when the UAV leaves the arena, else 0
float64 timeout         # -100 * c_f when T_max decisions pass without another outcome, else 0
float64 time            # -c_time * t (t = decision index within the episode)
