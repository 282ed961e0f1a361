# A fleet of the default scenario's robots, one process per component, on this machine only.
#   auranav launch src/auranav/runtime/launch/fleet.yaml      (Ctrl-C stops everything)
#   auranav order amiro1 "Stock 2"                            (in another terminal)
#   auranav status
#   auranav launch src/auranav/runtime/launch/fleet.yaml --restart   (dead nodes started again)
scenario: realtime.yaml
speed: 1.0
data_dir: ../../../../data
grace_s: 3
machines:
  local: {hub: tcp/127.0.0.1:7477}
nodes:
  - {kind: sim}
  - {kind: planner}
  - {kind: controller, robot: all}
  - {kind: sequencer, robot: all}   # plan sequencers of their own: a planner crash leaves robots driving
