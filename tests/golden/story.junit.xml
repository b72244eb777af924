<?xml version='1.0' encoding='utf-8'?>
<testsuites name="showc check">
  <testsuite name="showc check story" tests="59" failures="0" errors="0" skipped="2" file="shows/story.yaml">
    <testcase classname="showc.story" name="finite [show]" />
    <testcase classname="showc.story" name="min_separation [home -&gt; dawn]" />
    <testcase classname="showc.story" name="min_separation [dawn]" />
    <testcase classname="showc.story" name="min_separation [dawn -&gt; globe]" />
    <testcase classname="showc.story" name="min_separation [globe]" />
    <testcase classname="showc.story" name="min_separation [globe -&gt; tide]" />
    <testcase classname="showc.story" name="min_separation [tide]" />
    <testcase classname="showc.story" name="min_separation [tide -&gt; land]" />
    <testcase classname="showc.story" name="max_speed_xy [home -&gt; dawn]" />
    <testcase classname="showc.story" name="max_speed_xy [dawn]" />
    <testcase classname="showc.story" name="max_speed_xy [dawn -&gt; globe]" />
    <testcase classname="showc.story" name="max_speed_xy [globe]" />
    <testcase classname="showc.story" name="max_speed_xy [globe -&gt; tide]" />
    <testcase classname="showc.story" name="max_speed_xy [tide]" />
    <testcase classname="showc.story" name="max_speed_xy [tide -&gt; land]" />
    <testcase classname="showc.story" name="max_speed_up [home -&gt; dawn]" />
    <testcase classname="showc.story" name="max_speed_up [dawn]" />
    <testcase classname="showc.story" name="max_speed_up [dawn -&gt; globe]" />
    <testcase classname="showc.story" name="max_speed_up [globe]" />
    <testcase classname="showc.story" name="max_speed_up [globe -&gt; tide]" />
    <testcase classname="showc.story" name="max_speed_up [tide]" />
    <testcase classname="showc.story" name="max_speed_up [tide -&gt; land]" />
    <testcase classname="showc.story" name="max_speed_down [home -&gt; dawn]" />
    <testcase classname="showc.story" name="max_speed_down [dawn]" />
    <testcase classname="showc.story" name="max_speed_down [dawn -&gt; globe]" />
    <testcase classname="showc.story" name="max_speed_down [globe]" />
    <testcase classname="showc.story" name="max_speed_down [globe -&gt; tide]" />
    <testcase classname="showc.story" name="max_speed_down [tide]" />
    <testcase classname="showc.story" name="max_speed_down [tide -&gt; land]" />
    <testcase classname="showc.story" name="max_acceleration [home -&gt; dawn]" />
    <testcase classname="showc.story" name="max_acceleration [dawn]" />
    <testcase classname="showc.story" name="max_acceleration [dawn -&gt; globe]" />
    <testcase classname="showc.story" name="max_acceleration [globe]" />
    <testcase classname="showc.story" name="max_acceleration [globe -&gt; tide]" />
    <testcase classname="showc.story" name="max_acceleration [tide]" />
    <testcase classname="showc.story" name="max_acceleration [tide -&gt; land]" />
    <testcase classname="showc.story" name="max_altitude [home -&gt; dawn]" />
    <testcase classname="showc.story" name="max_altitude [dawn]" />
    <testcase classname="showc.story" name="max_altitude [dawn -&gt; globe]" />
    <testcase classname="showc.story" name="max_altitude [globe]" />
    <testcase classname="showc.story" name="max_altitude [globe -&gt; tide]" />
    <testcase classname="showc.story" name="max_altitude [tide]" />
    <testcase classname="showc.story" name="max_altitude [tide -&gt; land]" />
    <testcase classname="showc.story" name="ground [home -&gt; dawn]" />
    <testcase classname="showc.story" name="ground [dawn]" />
    <testcase classname="showc.story" name="ground [dawn -&gt; globe]" />
    <testcase classname="showc.story" name="ground [globe]" />
    <testcase classname="showc.story" name="ground [globe -&gt; tide]" />
    <testcase classname="showc.story" name="ground [tide]" />
    <testcase classname="showc.story" name="ground [tide -&gt; land]" />
    <testcase classname="showc.story" name="geofence [show]">
      <skipped message="not configured" />
    </testcase>
    <testcase classname="showc.story" name="arrival [dawn]" />
    <testcase classname="showc.story" name="arrival [globe]" />
    <testcase classname="showc.story" name="arrival [tide]" />
    <testcase classname="showc.story" name="hold [dawn]" />
    <testcase classname="showc.story" name="hold [globe]" />
    <testcase classname="showc.story" name="hold [tide]" />
    <testcase classname="showc.story" name="land [show]" />
    <testcase classname="showc.story" name="max_flight_time [show]">
      <skipped message="not configured" />
    </testcase>
  </testsuite>
</testsuites>
