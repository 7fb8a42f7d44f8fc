# Output of the depth encoder: the CNN embedding of the last four depth frames (oldest first).
std_msgs/Header header          # stamp and frame of the newest depth image in the stack
string model_id                 # manifest id of the encoder that produced the features
uint8 frames_valid              # distinct frames in the stack (1..4; fewer right after start-up)
float32[] features              # encoder output, length given by the manifest (128 by default)
