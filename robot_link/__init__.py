"""The plan on a real robot, and runs in the tools of the field (docs/ros.md).

One module per job: ``frame`` (the ROS ``map`` frame of a map_server YAML), ``messages`` (ROS 2
messages as plain dicts: the JSON rosbridge carries), ``cdr`` (those dicts as CDR with their
``ros2msg`` schemas), ``export`` (nav2 waypoints, nav2_route GeoJSON, ``nav_msgs/Path``),
``recording`` (a run as timed messages on ROS topics), ``mcap_file`` (a recording as MCAP),
``foxglove`` (the same channels live over the Foxglove WebSocket protocol), ``mission`` (the
word, the progressed formula and replanning on a pose that comes from outside), ``link`` (the
rosbridge client that drives nav2) and ``sim_bridge`` (a rosbridge server in front of the
simulated TurtleBot). Needs the ``ros`` extra (``pip install 'eltlvis[ros]'``); ``planner`` and
``robot_sim`` never import it.
"""
