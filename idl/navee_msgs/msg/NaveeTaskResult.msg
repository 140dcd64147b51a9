# One task of one frame in navee's NaveeFrameResult (navee::ros::NaveeTaskResult).

string task                       # task name, e.g. "traffic_light_state"
int32 planned_exit                # exit layer the exit table (or the fallback) asked for
int32 exit_layer                  # exit layer that produced the answer (deeper after escalation)
string label                      # argmax label; "" when scoring could not decide
string[] labels                   # candidate labels ...
float32[] probabilities           # ... and their probabilities at exit_layer (parallel to labels)
float32 confidence                # top label probability
string fallback                   # "" or fallback names joined with '+' (stale_pose, no_roi, low_confidence, ...)
string fallback_reason            # human-readable numbers behind the fallback
bool has_roi                      # roi is meaningful
sensor_msgs/RegionOfInterest roi  # the crop the task looked at (box tasks)
float32 ms                        # this task's own work
