name: x
robot:
  base:
    mass: 1e308
    inertia: [.03,0,0, 0,.03,0,0, 0,.05]
    collision: {type: box,size: [5,5,1]}
  limits: {thrust: [1,6],tilt_max: .6,base_torque: [3,3,1]}
  arm:
   links:
      - dh: &dh {}
        mass: 2
        com: [.1,0,0]
        inertia: [[1e-4,0,0],[0,1e-3,0],[0,0,1e-3]]
        radius: 2
        limits: &lim {q: [-2,2], dq: 3,tau: 5}
      - dh: *dh
        mass: 2
        com: [1,0,0]
        inertia: [1e-4,1e-3,1e-3]
        radius: 2
        limits: *lim
world:
 bounds: {min: [-3,-3,0],max: [3,1, 1]}
task:
  start: {xyz: [0,0,1],q: [1,0]}
  goal: {xyz: [1, 0,1],q: [.5,.5]}