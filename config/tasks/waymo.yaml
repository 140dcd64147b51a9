# Nav-EE recognition tasks on the Waymo Open Dataset (camera frames with 2D boxes).
#
# What is asked: one yes/no question per camera frame — "is there a person / a vehicle in this image?" —
# the scene-level recognition the Nav-EE paper evaluates on Waymo: whether the frame in front of the car
# holds a road user of that kind at all. A frame is `yes` when it has at least one box of the task's
# types (person: pedestrians and cyclists; vehicle: any motor vehicle), `no` otherwise (a presence-mode
# import).
#
# Crop policy: `frame`. The question is about the whole scene, and Waymo's road users are many and often
# small: cropping to one box would answer a different question and need a box the frame-level label does
# not have. The records of these tasks carry no box.
#
# Ids: Waymo's tasks are prefixed `waymo_` so that they can be loaded beside CODA's (config/tasks/), whose
# `vehicle` asks about one object crop, not about a whole frame.
#
# Scoring: first-token (▁Yes ▁yes ▁No ▁no are single, distinct LLaMA-2 pieces).
tasks:
  - id: waymo_person
    description: "Waymo: does the camera frame show a person (pedestrian or cyclist)?"
    question: "Is there a person, such as a pedestrian or a cyclist, in this image? Answer yes or no."
    labels:
      - {name: "yes", answers: ["Yes", "yes"]}
      - {name: "no", answers: ["No", "no"]}
    crop: frame

  - id: waymo_vehicle
    description: "Waymo: does the camera frame show a vehicle?"
    question: "Is there a vehicle, such as a car, truck, bus or motorcycle, in this image? Answer yes or no."
    labels:
      - {name: "yes", answers: ["Yes", "yes"]}
      - {name: "no", answers: ["No", "no"]}
    crop: frame
