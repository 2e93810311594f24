<library path="lib/libneurodyn_nodelets">
  <class name="neurodyn/Recognizer" type="neurodyn::RecognizerNodelet" base_class_type="nodelet::Nodelet">
    <description>
      One-shot object learning and recognition (Faubel and Schoener): subscribes image, publishes
      ~recognition; services ~learn, ~forget, ~list, ~save, ~load, ~reset.
    </description>
  </class>
</library>
