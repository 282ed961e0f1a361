# The observable state of a robot's plan sequencer (auranav.planning.messages.PlanState).
string robot
string state          # navigate_to_gateway, navigate_to_descent, navigate_to_goal, ...
int32 leg_index       # -1 without a plan
int32 leg_count
string leg_kind       # LEAVE, TRANSIT, DESCEND or ""
int32 start_tag       # -1 without a leg
int32 end_tag
int32 target_tag
string hold           # why the robot waits, "" while it drives
string detail         # last event or failure reason
float64 stamp_s       # seconds of the fleet's clock
