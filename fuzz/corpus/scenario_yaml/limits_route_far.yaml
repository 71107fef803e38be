duration_s: 1
reference: {type: route, points: [[0, 0], [1e300, 0]]}
compare:
  - {name: seg, reference: {type: route, segments: [[1e300, 0]]}}
  - {name: start, reference: {type: route, segments: [[1, 0]], start: [1e300, 0, 0]}}
