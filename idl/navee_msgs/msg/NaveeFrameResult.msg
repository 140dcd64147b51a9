# navee's result for one camera frame: the navigation context it ran under, one NaveeTaskResult per task
# that ran, and where the time went. Keyless; published per frame (navee::ros::NaveeFrameResult,
# include/navee/ros/messages.hpp; docs/ros-messages.md).

std_msgs/Header header            # stamp = the camera frame's stamp; frame_id = the camera's frame
string context                    # scene context the exit table was applied under
string next_context               # the context ahead on the route ("" when none)
float32 next_distance_m           # metres to next_context along the route; NaN when there is none
float32 pose_age_s                # age of the pose used for the context; NaN when there was no pose
navee_msgs/NaveeTaskResult[] tasks
int32 deepest_exit                # deepest exit layer any task used
bool late                         # the result missed the frame's deadline
float32 decode_ms                 # image -> pixels
float32 preprocess_ms             # crops, resize, tiles
float32 vision_ms                 # vision encoder + projector
float32 prefill_ms                # shared prefix (system text and image rows)
float32 tasks_ms                  # sum of the tasks' own work
float32 total_ms                  # wall time of the frame, start to result
