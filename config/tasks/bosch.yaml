# Nav-EE traffic-light task on the Bosch Small Traffic Lights Dataset (boxes labelled Red, Yellow, Green,
# off and arrow variants such as RedLeft or GreenStraightRight).
#
# What is asked: per traffic light, which light is lit — red, yellow, green, or off — the task the Nav-EE
# runtime switches to when the route approaches a traffic light (config/scene_contexts.yaml). Arrow
# variants count as their colour (the importer maps them); occluded lights are left out by the importer.
#
# Crop policy: `box`, grown by 50% of the box on each side and to at least 64 pixels. Bosch lights are tiny
# (a typical box is about 10 x 25 pixels of a 1280 x 720 frame): the whole frame would shrink the light to
# a pixel or two, and the box alone, upsampled to the vision tile, is a blurred coloured blob with no
# housing. The grown crop keeps the housing and the neighbouring lamps, so that "the top lamp is lit"
# reads as red even when the colour itself is washed out.
#
# Scoring: first-token. Every form's first LLaMA-2 piece is distinct across labels: ▁Red ▁red, ▁Y(ellow)
# ▁yellow ▁Am(ber), ▁Green ▁green, ▁Off ▁off ▁Dark ▁dark. Each label lists the words a model is likely
# to start its answer with; the question names the four expected ones.
tasks:
  - id: traffic_light_state
    description: "Bosch: which lamp of the traffic light is lit (red, yellow, green) or is it off?"
    question: "What colour is the traffic light showing? Answer with one word: red, yellow, green, or off if no light is lit."
    labels:
      - {name: red, answers: [Red, red]}
      - {name: yellow, answers: [Yellow, yellow, Amber]}
      - {name: green, answers: [Green, green]}
      - {name: "off", answers: ["Off", "off", Dark, dark]}
    scoring: first-token
    crop: {mode: box, margin: 0.5, min_size: 64}
