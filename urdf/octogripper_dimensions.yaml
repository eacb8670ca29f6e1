# The URDF's arm segments (SI units), from the actuator model: do not edit by hand.
# Written by scripts/build_urdf_dimensions.py (octogripper_ros/description.py says how);
# test/test_description.py fails when the model no longer gives these numbers.
alpha_4_5:
  taper_deg: 4.5
  segments:
    - {length: 0.02, radius: 0.0116651, mass: 0.009588, com_x: 0.00977555, ixx: 6.53577e-07, iyy: 6.45994e-07, bend_limit: 0.232}
    - {length: 0.02, radius: 0.0108793, mass: 0.00834022, com_x: 0.00975935, ixx: 4.94645e-07, iyy: 5.24937e-07, bend_limit: 0.484}
    - {length: 0.02, radius: 0.0100935, mass: 0.00717943, com_x: 0.00974063, ixx: 3.6664e-07, iyy: 4.22242e-07, bend_limit: 0.521}
    - {length: 0.02, radius: 0.00930771, mass: 0.00610561, com_x: 0.00971876, ixx: 2.65261e-07, iyy: 3.35759e-07, bend_limit: 0.563}
    - {length: 0.02, radius: 0.00852191, mass: 0.00511879, com_x: 0.00969286, ixx: 1.86529e-07, iyy: 2.635e-07, bend_limit: 0.613}
    - {length: 0.02, radius: 0.00773611, mass: 0.00421895, com_x: 0.00966171, ixx: 1.26789e-07, iyy: 2.03636e-07, bend_limit: 0.672}
    - {length: 0.02, radius: 0.00695031, mass: 0.00340609, com_x: 0.00962354, ixx: 8.27064e-08, iyy: 1.54501e-07, bend_limit: 0.744}
    - {length: 0.02, radius: 0.00616451, mass: 0.00268021, com_x: 0.00957568, ixx: 5.12701e-08, iyy: 1.14587e-07, bend_limit: 0.834}
    - {length: 0.02, radius: 0.0053787, mass: 0.00204133, com_x: 0.00951389, ixx: 2.97905e-08, iyy: 8.2552e-08, bend_limit: 0.948}
    - {length: 0.02, radius: 0.0045929, mass: 0.00148942, com_x: 0.0094311, ixx: 1.59008e-08, iyy: 5.72111e-08, bend_limit: 1.098}
alpha_9:
  taper_deg: 9.0
  segments:
    - {length: 0.02, radius: 0.0191533, mass: 0.0258534, com_x: 0.00972623, ixx: 4.7555e-06, iyy: 3.23796e-06, bend_limit: 0.141}
    - {length: 0.02, radius: 0.0175793, mass: 0.021781, com_x: 0.00970174, ixx: 3.37675e-06, iyy: 2.41284e-06, bend_limit: 0.298}
    - {length: 0.02, radius: 0.0160053, mass: 0.0180576, com_x: 0.00967246, ixx: 2.32221e-06, iyy: 1.76146e-06, bend_limit: 0.326}
    - {length: 0.02, radius: 0.0144312, mass: 0.0146832, com_x: 0.0096368, ixx: 1.53654e-06, iyy: 1.25615e-06, bend_limit: 0.359}
    - {length: 0.02, radius: 0.0128572, mass: 0.0116579, com_x: 0.00959244, ixx: 9.69578e-07, iyy: 8.71827e-07, bend_limit: 0.401}
    - {length: 0.02, radius: 0.0112832, mass: 0.00898153, com_x: 0.00953575, ixx: 5.76348e-07, iyy: 5.86003e-07, bend_limit: 0.453}
    - {length: 0.02, radius: 0.00970912, mass: 0.00665419, com_x: 0.0094608, ixx: 3.17065e-07, iyy: 3.78787e-07, bend_limit: 0.522}
    - {length: 0.02, radius: 0.00813509, mass: 0.00467587, com_x: 0.00935706, ixx: 1.57132e-07, iyy: 2.32879e-07, bend_limit: 0.615}
    - {length: 0.02, radius: 0.00656105, mass: 0.00304656, com_x: 0.00920415, ixx: 6.7141e-08, iyy: 1.33578e-07, bend_limit: 0.748}
    - {length: 0.02, radius: 0.00498702, mass: 0.00176627, com_x: 0.0089566, ixx: 2.28708e-08, iyy: 6.87745e-08, bend_limit: 0.956}
