<?xml version="1.0" encoding="UTF-8" ?>
<!--
  Fast DDS (rmw_fastrtps_cpp): a participant announces itself 30 times, 0.1 s apart, when it
  starts, instead of Fast DDS's 5. With the default, two processes started 0.3 to 1.5 s apart on
  this machine heard each other only at the older one's next periodic announcement, 2.4 to
  3.0 s later, in 5 of 10 starts (0.01 to 0.2 s in the others); with this profile 0.1 to 0.2 s
  in 10 of 10. fikm's own launchers (make test, fikm demo, fikm bench: private_env in
  fikm_ros/live/processes.py) use it unless FASTRTPS_DEFAULT_PROFILES_FILE is set. To use it
  with ros2 run or ros2 launch:
    export FASTRTPS_DEFAULT_PROFILES_FILE=$(ros2 pkg prefix fikm_ros)/share/fikm_ros/config/fastdds_discovery.xml
-->
<profiles xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <participant profile_name="fikm_discovery" is_default_profile="true">
    <rtps>
      <builtin>
        <discovery_config>
          <initialAnnouncements>
            <count>30</count>
            <period><nanosec>100000000</nanosec></period>
          </initialAnnouncements>
        </discovery_config>
      </builtin>
    </rtps>
  </participant>
</profiles>
