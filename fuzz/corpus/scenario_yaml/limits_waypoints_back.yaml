duration_s: 1
reference: {type: waypoints, points: [[0, 0], [1, 0], [0, 0], [1, 0]]}
