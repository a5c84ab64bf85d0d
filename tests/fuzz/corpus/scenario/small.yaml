layouts:
  - {type: road, end_x: 50}
robot: {orf: {rays: 90, resolution_deg: 4}}
methods: [random, lmd_code]
episode: {steps: 5}
