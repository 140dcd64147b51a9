# CODA (COCO-format corner-case annotations) -> the tasks of config/tasks/coda.yaml, for
#   navee dataset import coco --annotations corner_case.json --mapping config/datasets/coda_mapping.yaml ...
# Each object task gets its own category's objects as "yes" and the other road users as hard "no"s from the
# same scenes. Category names follow CODA's released files; a mapped category that a file does not define
# is reported (so a renamed category cannot silently drop a class), categories no task maps are skipped and
# counted.
tasks:
  - task: pedestrian
    mode: object
    categories: {pedestrian: "yes", cyclist: "no", car: "no", truck: "no", bus: "no", motorcycle: "no", dog: "no"}
  - task: cyclist
    mode: object
    categories: {cyclist: "yes", pedestrian: "no", car: "no", motorcycle: "no", bicycle: "no"}
  - task: vehicle
    mode: object
    categories: {car: "yes", truck: "yes", bus: "yes", motorcycle: "yes", pedestrian: "no", cyclist: "no", dog: "no"}
  - task: animal
    mode: object
    categories: {dog: "yes", pedestrian: "no", cyclist: "no", car: "no"}
min_box_size: 8
