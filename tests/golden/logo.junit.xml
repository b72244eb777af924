<?xml version='1.0' encoding='utf-8'?>
<testsuites name="showc check">
  <testsuite name="showc check logo" tests="43" failures="0" errors="0" skipped="2" file="shows/logo.yaml">
    <testcase classname="showc.logo" name="finite [show]" />
    <testcase classname="showc.logo" name="min_separation [home -&gt; logo-outline]" />
    <testcase classname="showc.logo" name="min_separation [logo-outline]" />
    <testcase classname="showc.logo" name="min_separation [logo-outline -&gt; logo-fill]" />
    <testcase classname="showc.logo" name="min_separation [logo-fill]" />
    <testcase classname="showc.logo" name="min_separation [logo-fill -&gt; land]" />
    <testcase classname="showc.logo" name="max_speed_xy [home -&gt; logo-outline]" />
    <testcase classname="showc.logo" name="max_speed_xy [logo-outline]" />
    <testcase classname="showc.logo" name="max_speed_xy [logo-outline -&gt; logo-fill]" />
    <testcase classname="showc.logo" name="max_speed_xy [logo-fill]" />
    <testcase classname="showc.logo" name="max_speed_xy [logo-fill -&gt; land]" />
    <testcase classname="showc.logo" name="max_speed_up [home -&gt; logo-outline]" />
    <testcase classname="showc.logo" name="max_speed_up [logo-outline]" />
    <testcase classname="showc.logo" name="max_speed_up [logo-outline -&gt; logo-fill]" />
    <testcase classname="showc.logo" name="max_speed_up [logo-fill]" />
    <testcase classname="showc.logo" name="max_speed_up [logo-fill -&gt; land]" />
    <testcase classname="showc.logo" name="max_speed_down [home -&gt; logo-outline]" />
    <testcase classname="showc.logo" name="max_speed_down [logo-outline]" />
    <testcase classname="showc.logo" name="max_speed_down [logo-outline -&gt; logo-fill]" />
    <testcase classname="showc.logo" name="max_speed_down [logo-fill]" />
    <testcase classname="showc.logo" name="max_speed_down [logo-fill -&gt; land]" />
    <testcase classname="showc.logo" name="max_acceleration [home -&gt; logo-outline]" />
    <testcase classname="showc.logo" name="max_acceleration [logo-outline]" />
    <testcase classname="showc.logo" name="max_acceleration [logo-outline -&gt; logo-fill]" />
    <testcase classname="showc.logo" name="max_acceleration [logo-fill]" />
    <testcase classname="showc.logo" name="max_acceleration [logo-fill -&gt; land]" />
    <testcase classname="showc.logo" name="max_altitude [home -&gt; logo-outline]" />
    <testcase classname="showc.logo" name="max_altitude [logo-outline]" />
    <testcase classname="showc.logo" name="max_altitude [logo-outline -&gt; logo-fill]" />
    <testcase classname="showc.logo" name="max_altitude [logo-fill]" />
    <testcase classname="showc.logo" name="max_altitude [logo-fill -&gt; land]" />
    <testcase classname="showc.logo" name="ground [home -&gt; logo-outline]" />
    <testcase classname="showc.logo" name="ground [logo-outline]" />
    <testcase classname="showc.logo" name="ground [logo-outline -&gt; logo-fill]" />
    <testcase classname="showc.logo" name="ground [logo-fill]" />
    <testcase classname="showc.logo" name="ground [logo-fill -&gt; land]" />
    <testcase classname="showc.logo" name="geofence [show]">
      <skipped message="not configured" />
    </testcase>
    <testcase classname="showc.logo" name="arrival [logo-outline]" />
    <testcase classname="showc.logo" name="arrival [logo-fill]" />
    <testcase classname="showc.logo" name="hold [logo-outline]" />
    <testcase classname="showc.logo" name="hold [logo-fill]" />
    <testcase classname="showc.logo" name="land [show]" />
    <testcase classname="showc.logo" name="max_flight_time [show]">
      <skipped message="not configured" />
    </testcase>
  </testsuite>
</testsuites>
