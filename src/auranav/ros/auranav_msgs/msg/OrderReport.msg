# Status of one transport order (auranav.planning.messages.OrderReport).
int32 order_id        # from 1, in submission order
string robot
string station        # as given
int32 target_tag      # the station's RFID tag, -1 when the station is unknown
string status         # queued, running, succeeded, failed or cancelled
string reason         # why it failed, "" otherwise
float64 submitted_s   # times in seconds of the fleet's clock (/clock), -1 = not yet
float64 started_s
float64 ended_s
