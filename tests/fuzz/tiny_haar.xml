<?xml version="1.0"?>
<!-- SPDX-License-Identifier: Apache-2.0 -->
<!-- A hand-made 2-stage, 3-feature Haar cascade: the seed of the detector-blob fuzz target. -->
<opencv_storage>
<cascade>
  <stageType>BOOST</stageType>
  <featureType>HAAR</featureType>
  <height>20</height>
  <width>20</width>
  <stageParams><boostType>GAB</boostType><minHitRate>0.995</minHitRate><maxFalseAlarm>0.5</maxFalseAlarm><weightTrimRate>0.95</weightTrimRate><maxDepth>1</maxDepth><maxWeakCount>100</maxWeakCount></stageParams>
  <featureParams><maxCatCount>0</maxCatCount><featSize>1</featSize><mode>BASIC</mode></featureParams>
  <stageNum>2</stageNum>
  <stages>
    <_>
      <maxWeakCount>2</maxWeakCount>
      <stageThreshold>-0.5</stageThreshold>
      <weakClassifiers>
        <_><internalNodes>0 -1 0 -0.01</internalNodes><leafValues>0.5 -0.5</leafValues></_>
        <_><internalNodes>0 -1 1 0.02</internalNodes><leafValues>-0.4 0.6</leafValues></_>
      </weakClassifiers>
    </_>
    <_>
      <maxWeakCount>1</maxWeakCount>
      <stageThreshold>-0.2</stageThreshold>
      <weakClassifiers>
        <_><internalNodes>0 -1 2 0.0</internalNodes><leafValues>0.3 -0.3</leafValues></_>
      </weakClassifiers>
    </_>
  </stages>
  <features>
    <_><rects><_>2 4 16 6 -1.</_><_>2 7 16 3 2.</_></rects></_>
    <_><rects><_>5 5 10 10 -1.</_><_>8 5 4 10 3.</_></rects></_>
    <_><rects><_>0 0 20 10 -1.</_><_>0 10 20 10 1.</_></rects><tilted>0</tilted></_>
  </features>
</cascade>
</opencv_storage>
