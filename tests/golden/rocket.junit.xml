<?xml version='1.0' encoding='utf-8'?>
<testsuites name="showc check">
  <testsuite name="showc check rocket" tests="43" failures="0" errors="0" skipped="2" file="shows/rocket.yaml">
    <testcase classname="showc.rocket" name="finite [show]" />
    <testcase classname="showc.rocket" name="min_separation [home -&gt; rocket-surface]" />
    <testcase classname="showc.rocket" name="min_separation [rocket-surface]" />
    <testcase classname="showc.rocket" name="min_separation [rocket-surface -&gt; rocket-volume]" />
    <testcase classname="showc.rocket" name="min_separation [rocket-volume]" />
    <testcase classname="showc.rocket" name="min_separation [rocket-volume -&gt; land]" />
    <testcase classname="showc.rocket" name="max_speed_xy [home -&gt; rocket-surface]" />
    <testcase classname="showc.rocket" name="max_speed_xy [rocket-surface]" />
    <testcase classname="showc.rocket" name="max_speed_xy [rocket-surface -&gt; rocket-volume]" />
    <testcase classname="showc.rocket" name="max_speed_xy [rocket-volume]" />
    <testcase classname="showc.rocket" name="max_speed_xy [rocket-volume -&gt; land]" />
    <testcase classname="showc.rocket" name="max_speed_up [home -&gt; rocket-surface]" />
    <testcase classname="showc.rocket" name="max_speed_up [rocket-surface]" />
    <testcase classname="showc.rocket" name="max_speed_up [rocket-surface -&gt; rocket-volume]" />
    <testcase classname="showc.rocket" name="max_speed_up [rocket-volume]" />
    <testcase classname="showc.rocket" name="max_speed_up [rocket-volume -&gt; land]" />
    <testcase classname="showc.rocket" name="max_speed_down [home -&gt; rocket-surface]" />
    <testcase classname="showc.rocket" name="max_speed_down [rocket-surface]" />
    <testcase classname="showc.rocket" name="max_speed_down [rocket-surface -&gt; rocket-volume]" />
    <testcase classname="showc.rocket" name="max_speed_down [rocket-volume]" />
    <testcase classname="showc.rocket" name="max_speed_down [rocket-volume -&gt; land]" />
    <testcase classname="showc.rocket" name="max_acceleration [home -&gt; rocket-surface]" />
    <testcase classname="showc.rocket" name="max_acceleration [rocket-surface]" />
    <testcase classname="showc.rocket" name="max_acceleration [rocket-surface -&gt; rocket-volume]" />
    <testcase classname="showc.rocket" name="max_acceleration [rocket-volume]" />
    <testcase classname="showc.rocket" name="max_acceleration [rocket-volume -&gt; land]" />
    <testcase classname="showc.rocket" name="max_altitude [home -&gt; rocket-surface]" />
    <testcase classname="showc.rocket" name="max_altitude [rocket-surface]" />
    <testcase classname="showc.rocket" name="max_altitude [rocket-surface -&gt; rocket-volume]" />
    <testcase classname="showc.rocket" name="max_altitude [rocket-volume]" />
    <testcase classname="showc.rocket" name="max_altitude [rocket-volume -&gt; land]" />
    <testcase classname="showc.rocket" name="ground [home -&gt; rocket-surface]" />
    <testcase classname="showc.rocket" name="ground [rocket-surface]" />
    <testcase classname="showc.rocket" name="ground [rocket-surface -&gt; rocket-volume]" />
    <testcase classname="showc.rocket" name="ground [rocket-volume]" />
    <testcase classname="showc.rocket" name="ground [rocket-volume -&gt; land]" />
    <testcase classname="showc.rocket" name="geofence [show]">
      <skipped message="not configured" />
    </testcase>
    <testcase classname="showc.rocket" name="arrival [rocket-surface]" />
    <testcase classname="showc.rocket" name="arrival [rocket-volume]" />
    <testcase classname="showc.rocket" name="hold [rocket-surface]" />
    <testcase classname="showc.rocket" name="hold [rocket-volume]" />
    <testcase classname="showc.rocket" name="land [show]" />
    <testcase classname="showc.rocket" name="max_flight_time [show]">
      <skipped message="not configured" />
    </testcase>
  </testsuite>
</testsuites>
