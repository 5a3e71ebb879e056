<?xml version="1.0" encoding="UTF-8" ?>
<!--
  Copyright 2026 artplan_ros maintainers
  SPDX-License-Identifier: Apache-2.0

  Fast DDS discovery for a graph whose processes start at the same moment
  (bringup gives it to its children as FASTRTPS_DEFAULT_PROFILES_FILE unless
  that variable is already set). Measured here with the defaults (5 initial
  announcements 100 ms apart, then one every 3 s): a participant created
  after another's initial announcements often saw it only at the next periodic
  announcement, 2-3 s later. 30 initial announcements (3 s, the graph's
  start-up spread) and one a second after that keep discovery within a second
  (BENCHMARKS.md). Only participant discovery is set here; the rmw's own
  settings (ROS_AUTOMATIC_DISCOVERY_RANGE, transports) apply on top as before.
-->
<profiles xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <participant profile_name="artplan_discovery" is_default_profile="true">
    <rtps>
      <builtin>
        <discovery_config>
          <leaseAnnouncement>
            <sec>1</sec>
          </leaseAnnouncement>
          <initialAnnouncements>
            <count>30</count>
            <period>
              <nanosec>100000000</nanosec>
            </period>
          </initialAnnouncements>
        </discovery_config>
      </builtin>
    </rtps>
  </participant>
</profiles>
