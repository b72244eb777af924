<?xml version='1.0' encoding='utf-8'?>
<testsuites name="showc check">
  <testsuite name="showc check music" tests="59" failures="0" errors="0" skipped="2" file="shows/music.yaml">
    <testcase classname="showc.music" name="finite [show]" />
    <testcase classname="showc.music" name="min_separation [home -&gt; ring]" />
    <testcase classname="showc.music" name="min_separation [ring]" />
    <testcase classname="showc.music" name="min_separation [ring -&gt; globe]" />
    <testcase classname="showc.music" name="min_separation [globe]" />
    <testcase classname="showc.music" name="min_separation [globe -&gt; wall]" />
    <testcase classname="showc.music" name="min_separation [wall]" />
    <testcase classname="showc.music" name="min_separation [wall -&gt; land]" />
    <testcase classname="showc.music" name="max_speed_xy [home -&gt; ring]" />
    <testcase classname="showc.music" name="max_speed_xy [ring]" />
    <testcase classname="showc.music" name="max_speed_xy [ring -&gt; globe]" />
    <testcase classname="showc.music" name="max_speed_xy [globe]" />
    <testcase classname="showc.music" name="max_speed_xy [globe -&gt; wall]" />
    <testcase classname="showc.music" name="max_speed_xy [wall]" />
    <testcase classname="showc.music" name="max_speed_xy [wall -&gt; land]" />
    <testcase classname="showc.music" name="max_speed_up [home -&gt; ring]" />
    <testcase classname="showc.music" name="max_speed_up [ring]" />
    <testcase classname="showc.music" name="max_speed_up [ring -&gt; globe]" />
    <testcase classname="showc.music" name="max_speed_up [globe]" />
    <testcase classname="showc.music" name="max_speed_up [globe -&gt; wall]" />
    <testcase classname="showc.music" name="max_speed_up [wall]" />
    <testcase classname="showc.music" name="max_speed_up [wall -&gt; land]" />
    <testcase classname="showc.music" name="max_speed_down [home -&gt; ring]" />
    <testcase classname="showc.music" name="max_speed_down [ring]" />
    <testcase classname="showc.music" name="max_speed_down [ring -&gt; globe]" />
    <testcase classname="showc.music" name="max_speed_down [globe]" />
    <testcase classname="showc.music" name="max_speed_down [globe -&gt; wall]" />
    <testcase classname="showc.music" name="max_speed_down [wall]" />
    <testcase classname="showc.music" name="max_speed_down [wall -&gt; land]" />
    <testcase classname="showc.music" name="max_acceleration [home -&gt; ring]" />
    <testcase classname="showc.music" name="max_acceleration [ring]" />
    <testcase classname="showc.music" name="max_acceleration [ring -&gt; globe]" />
    <testcase classname="showc.music" name="max_acceleration [globe]" />
    <testcase classname="showc.music" name="max_acceleration [globe -&gt; wall]" />
    <testcase classname="showc.music" name="max_acceleration [wall]" />
    <testcase classname="showc.music" name="max_acceleration [wall -&gt; land]" />
    <testcase classname="showc.music" name="max_altitude [home -&gt; ring]" />
    <testcase classname="showc.music" name="max_altitude [ring]" />
    <testcase classname="showc.music" name="max_altitude [ring -&gt; globe]" />
    <testcase classname="showc.music" name="max_altitude [globe]" />
    <testcase classname="showc.music" name="max_altitude [globe -&gt; wall]" />
    <testcase classname="showc.music" name="max_altitude [wall]" />
    <testcase classname="showc.music" name="max_altitude [wall -&gt; land]" />
    <testcase classname="showc.music" name="ground [home -&gt; ring]" />
    <testcase classname="showc.music" name="ground [ring]" />
    <testcase classname="showc.music" name="ground [ring -&gt; globe]" />
    <testcase classname="showc.music" name="ground [globe]" />
    <testcase classname="showc.music" name="ground [globe -&gt; wall]" />
    <testcase classname="showc.music" name="ground [wall]" />
    <testcase classname="showc.music" name="ground [wall -&gt; land]" />
    <testcase classname="showc.music" name="geofence [show]">
      <skipped message="not configured" />
    </testcase>
    <testcase classname="showc.music" name="arrival [ring]" />
    <testcase classname="showc.music" name="arrival [globe]" />
    <testcase classname="showc.music" name="arrival [wall]" />
    <testcase classname="showc.music" name="hold [ring]" />
    <testcase classname="showc.music" name="hold [globe]" />
    <testcase classname="showc.music" name="hold [wall]" />
    <testcase classname="showc.music" name="land [show]" />
    <testcase classname="showc.music" name="max_flight_time [show]">
      <skipped message="not configured" />
    </testcase>
  </testsuite>
</testsuites>
