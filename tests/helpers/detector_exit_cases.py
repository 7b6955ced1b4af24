"""The detector's exits: one image per way it can say "not seen"."""

from __future__ import annotations



#: (reason, camera, pose (x, y, h [m], roll, pitch, yaw [rad]), modification); the comment
#: names the stage and the exit the frame leaves by (each a different line of detector.py)
EXITS = [
    ('runway out of view', 'cc', (-828.894594633, -37.795270941, 145.606597899, 0.021303245, -0.117738205, 0.352382137), ('vstretch', 0.954792244)),  # _lit_band: nothing lit
    ('runway beginning below the image', 'cc', (-576.832162131, 18.023515046, 90.471139443, -0.038410229, 0.088681072, 0.1614335), ('occlude', (53, 518, 128, 164))),  # _lit_band: bottom row lit
    ('runway beginning not fully within image width', 'cc', (-685.711855326, -29.27666422, 75.069606459, -0.165621838, -0.143625003, 0.305878151), None),  # _full_rows: near rows touch a side border
    ('too few rows', 'cc', (-1455.188865692, 1.285486844, 80.35416148, 0.06896969, 0.053878812, 0.138059577), ('vstretch', 0.559389315)),  # _full_rows: first too few rows (the band)
    ('too few rows', 'cc', (-1098.030402882, 32.954730581, 174.681784343, 0.092995284, -0.183196004, -0.199847689), ('stretch', 1.560883324)),  # _full_rows: second (contiguous rows)
    ('too few rows', 'cc', (-982.593641596, 9.53443737, 213.486429411, -0.095684949, -0.212384843, 0.14664136), ('stretch', 1.744280426)),  # _full_rows: third (after the border rows)
    ('side edge is a vertical image line (occluder?)', 'cc', (-934.923586004, -9.148790649, 110.032809401, 0.170112392, 0.072059086, 0.05716108), None),  # _full_rows: vertical side edge
    ('side edges are not straight lines', 'cc', (-732.934551903, 38.458975984, 157.566044324, 0.125546387, -0.036529901, -0.272578816), ('stretch', 0.737369218)),  # _side_lines: side lines
    ('runway does not widen toward the beginning', 'small', (-85.944211436, 30.097504649, 14.101749091, -0.018022847, -0.022848455, -0.217268504), ('flip', None)),  # _side_lines: not widening (upside down)
    ('vanishing point cannot be bounded', 'cc', (-1206.701064457, -10.598399643, 243.097350575, -0.096910437, -0.209058279, 0.280873631), None),  # _side_lines: vanishing point
    ('too few columns on the runway beginning', 'cc', (-67.426670331, -32.662821029, 4.922096053, 0.274609376, 0.034580943, 0.449643358), None),  # _near_edge: columns
    ('runway beginning not contiguous', 'cc', (-362.636031794, -4.770922777, 64.273828763, -0.190591512, -0.148643911, -0.109633423), ('occlude', (160, 545, 131, 404))),  # _near_edge: contiguity
    ('runway beginning is not a straight line', 'cc', (-512.742571707, -14.568824127, 65.630775755, -0.06258872, -0.170872591, 0.281783672), ('vstretch', 1.661265269)),  # _near_edge: first straightness check
    ('runway beginning is not a straight line', 'cc', (-908.122011636, 25.019343771, 147.428787985, -0.169743705, -0.192541389, -0.199371931), ('vstretch', 1.403564365)),  # _near_edge: second straightness check
    ('roll too large to bound', 'cc', (-737.862873895, 9.621792671, 94.841993196, 0.24425849, 0.043785513, 0.09097799), None),  # _near_edge: roll
    ('runway beginning rows ambiguous', 'cc', (-570.211737453, -24.145671965, 125.01261864, -0.02947117, -0.140187066, 0.184322806), ('occlude', (431, 500, 285, 476))),  # _corners: rows above the corners
    ('runway beginning columns ambiguous', 'cc', (-1122.000492865, 36.726554088, 86.106095077, 0.037852133, -0.035380804, -0.154477772), None),  # _corners: pre-stage columns
    ('runway beginning rows ambiguous', 'small', (-224.959113747, 23.102193305, 16.287764861, -0.058736529, 0.066421125, -0.302041641), None),  # _corners: measured near slope
    ('marker not found', 'cc', (-328.875609098, 34.571442934, 49.441679562, -0.031254225, -0.220286821, -0.15684405), ('occlude', (94, 552, 80, 145))),  # _marker_and_roll: no marker
    ('marker not fully within image', 'cc', (-267.566130835, 23.179696904, 45.614374471, -0.004997915, -0.004237014, -0.319018962), None),  # _marker_and_roll: marker cut by one side border
    ('runway narrower or wider than its known size allows (occluded?)', 'cc', (-657.05137981, -12.303955388, 92.545367284, -0.103064961, -0.132052568, 0.192473735), ('occlude', (10, 599, 257, 322))),  # _marker_and_roll: known size
    ('roll cannot be bounded', 'cc', (-302.332509769, 8.117551313, 659.685329248, -0.20272036579, -1.048524336338, -0.056751749259), None),  # _marker_and_roll: roll (a steep look down: the vanishing point lies far above the image)
    ('side edge bends into a vertical image line (occluder?)', 'cc', (-952.981440583, 4.556818933, 86.047461391, -0.152665033, -0.037045055, 0.015259615), None),  # _marker_and_roll: occluder kink
]
