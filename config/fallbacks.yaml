# Safety fallbacks of navee's online runtime (navee drive --fallbacks, navee autoware). Every key is checked
# on load (unknown keys, wrong types and negative numbers are errors naming this file, the line and the
# key); an absent key takes the default in brackets. Relative paths resolve against this file's folder.
# Each fallback that fires is written on the task it changed (frames.jsonl: "fallback" and
# "fallback_reason") and counted in the drive's summary and report.

stale_pose:
  max_age_s: 0.5        # [s >= 0, default 0.5] a frame whose newest pose is older than this (or that has
                        # no pose at all) cannot trust the scene context the map gave
  action: full_depth    # [full_depth | table, default full_depth] full_depth: the last known context's
                        # tasks at all L blocks; table: the exit layers of a conservative exit table
  # table: exits-conservative.yaml   # [file, required with action: table] made for the same model files

stale_route:
  max_age_s: 0          # [s >= 0, default 0] 0: a route stays valid once received; only a missing route
                        # is stale (the planner republishes on every change)
  action: full_depth    # [full_depth | table, default full_depth] as for stale_pose

missing_context:        # a scene context the exit table has no tasks for
  contexts: context_tasks.yaml   # [file, default none] its default tasks, run at full depth
  tasks: [vehicle]      # [task ids, default none] for a context that map does not name either

confidence:             # confidence escalation
  tau: 0.0              # [0..1, default 0 = off] top label probability under tau -> continue deeper, reusing
                        # the KV cache and residuals of the blocks already run
  step: 0               # [blocks >= 0, default 0] blocks added per step; 0: straight to full depth

deadline:
  deadline_ms: 0        # [ms >= 0, default 0 = none] a frame finishing later than this after its arrival
                        # is marked late
  queue_capacity: 1     # [>= 1, default 1] frames waiting while one runs (navee drive --realtime, the
                        # Autoware node); a newer frame displaces the oldest: the newest frame wins
  start_late: run       # [run | drop, default run] a frame already past its deadline when it could start:
                        # run it (marked late) or drop it

no_roi: full_depth      # [full_depth | skip, default full_depth] a task that crops to a detector's box,
                        # on a frame that carries no ROI for it: the whole frame at full depth (its exit
                        # was profiled on crops), or skip it
