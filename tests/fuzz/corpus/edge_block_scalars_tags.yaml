%YAML 1.2
---
name: !!str "tags"
description: |
  literal block
  scalar
gravity: !!float 9.8
robot:
  base: {mass: 2., inertia: [1, 1, 1.5], collision: {type: cylinder, radius: 1e-1, length: .5}}
  limits: {thrust: [0, +40], tilt_max: 0.5, base_torque: [1, 1, 1]}
  arm: ~
world: {bounds: {min: [-1, -1, -1], max: [1, 1, 1]}, obstacles: []}
task: {payload: 0, start: {xyz: [0, 0, 0], q: []}, via: ~, goal: {xyz: [1, 1, 1]}}
expect: infeasible
...
