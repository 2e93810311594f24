objects:
  - object: hand
    z: 0.1
    path: {speed: 0.1, loop: true, points: [[0.1, 0.2], {x: 0.3, wait_s: 1}]}
