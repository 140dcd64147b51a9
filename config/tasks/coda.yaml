# Nav-EE recognition tasks on CODA (corner cases of autonomous driving; COCO-format box annotations).
#
# What is asked: one yes/no question per annotated object — "is this a pedestrian / cyclist / vehicle /
# animal?" — as in the Nav-EE paper's CODA evaluation, where each driving task is a recognition question
# whose answer the early-exit layer must get right. The manifest (navee dataset import coco, with a
# category -> task/label map) gives every object of a task's own category the label `yes` and objects of
# the other categories `no`, so each task sees positives and hard negatives from the same scenes.
#
# Crop policy: `box`. CODA's corner cases are single, often small or unusual objects in a large frame; the
# whole frame would ask "is there a pedestrian anywhere?", which is a different (and for a rare object an
# almost always "no") question. The crop is the object's box grown by 25% on each side — a pedestrian
# without the kerb or a cyclist without the bicycle around them is hard to name even for a person — and
# to at least 64 pixels, so that a distant object is not upsampled from a few pixels to the vision tile.
#
# Scoring: first-token. " Yes"/" yes" and " No"/" no" are single, distinct LLaMA-2 pieces (▁Yes ▁yes ▁No
# ▁no), so one lens evaluation over four output rows scores every layer. The question names the answer
# words so that the model answers with them rather than with a sentence.
tasks:
  - id: pedestrian
    description: "CODA: is the object a pedestrian (a person on foot)?"
    question: "Is there a pedestrian in this image? Answer yes or no."
    labels:
      - {name: "yes", answers: ["Yes", "yes"]}
      - {name: "no", answers: ["No", "no"]}
    crop: {mode: box, margin: 0.25, min_size: 64}

  - id: cyclist
    description: "CODA: is the object a cyclist (a person riding a bicycle)?"
    question: "Is there a cyclist in this image? Answer yes or no."
    labels:
      - {name: "yes", answers: ["Yes", "yes"]}
      - {name: "no", answers: ["No", "no"]}
    crop: {mode: box, margin: 0.25, min_size: 64}

  - id: vehicle
    description: "CODA: is the object a vehicle (car, truck, bus, motorcycle, ...)?"
    question: "Is there a vehicle, such as a car, truck, bus or motorcycle, in this image? Answer yes or no."
    labels:
      - {name: "yes", answers: ["Yes", "yes"]}
      - {name: "no", answers: ["No", "no"]}
    crop: {mode: box, margin: 0.25, min_size: 64}

  - id: animal
    description: "CODA: is the object an animal (dog, cat, horse, deer, bird, ...)?"
    question: "Is there an animal in this image? Answer yes or no."
    labels:
      - {name: "yes", answers: ["Yes", "yes"]}
      - {name: "no", answers: ["No", "no"]}
    crop: {mode: box, margin: 0.25, min_size: 64}
